// Stage `render`: a frame's shapes (src/output/frames.rs `layout`) filled by
// the GPU into an offscreen texture. One instance per shape: a quad around
// the segment a-b grown by r; the fragment keeps the pixels whose centres lie
// within r of the segment, the same set the CPU rasteriser `fill` takes.

struct View {
    size: vec2<f32>,
    pad: vec2<f32>,
}

@group(0) @binding(0) var<uniform> view: View;

struct Out {
    @builtin(position) pos: vec4<f32>,
    @location(0) @interpolate(flat) a: vec2<f32>,
    @location(1) @interpolate(flat) b: vec2<f32>,
    @location(2) @interpolate(flat) r: f32,
    @location(3) @interpolate(flat) color: u32,
}

@vertex
fn vs(
    @builtin(vertex_index) v: u32,
    @location(0) a: vec2<f32>,
    @location(1) b: vec2<f32>,
    @location(2) r: f32,
    @location(3) color: u32,
) -> Out {
    // Two triangles: corners (0,0) (1,0) (0,1) (0,1) (1,0) (1,1).
    let cx = array<f32, 6>(0.0, 1.0, 0.0, 0.0, 1.0, 1.0);
    let cy = array<f32, 6>(0.0, 0.0, 1.0, 1.0, 0.0, 1.0);
    let lo = min(a, b) - vec2<f32>(r + 1.0);
    let hi = max(a, b) + vec2<f32>(r + 1.0);
    let p = mix(lo, hi, vec2<f32>(cx[v], cy[v]));
    var o: Out;
    // Pixels (y down) to clip space (y up).
    o.pos = vec4<f32>(2.0 * p.x / view.size.x - 1.0, 1.0 - 2.0 * p.y / view.size.y, 0.0, 1.0);
    o.a = a;
    o.b = b;
    o.r = r;
    o.color = color;
    return o;
}

@fragment
fn fs(i: Out) -> @location(0) vec4<f32> {
    // i.pos.xy is the pixel centre (x + 0.5, y + 0.5).
    let p = i.pos.xy - i.a;
    let ab = i.b - i.a;
    let t = clamp(dot(p, ab) / max(dot(ab, ab), 1e-12), 0.0, 1.0);
    let d = p - t * ab;
    if dot(d, d) > i.r * i.r {
        discard;
    }
    return unpack4x8unorm(i.color);
}

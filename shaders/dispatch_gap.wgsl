// dispatch_gap.wgsl: not a stage. One invocation adds 1 to a counter that
// the dispatch before it wrote, so a run of these dispatches is a chain of
// dependent operations with no work: `rbc-sph bench --dispatch-gap` times
// it, the floor under every dispatch of a step on that adapter.
@group(0) @binding(0) var<storage, read_write> counter: array<u32>;

@compute @workgroup_size(1)
fn tick() {
    counter[0] = counter[0] + 1u;
}

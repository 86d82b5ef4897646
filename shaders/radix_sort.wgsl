// radix_sort.wgsl: stage `sort`, the middle: a stable LSD radix sort of
// (key, index) pairs, 4 bits per pass, with no subgroup operations so it
// runs on every backend (llvmpipe included). The first pass's digit counts
// per block of 128 come from `sort_keys` (sort_keys.wgsl), which adds each
// key as it writes it; then per pass `sort_scan` turns the
// digit-major counts into global offsets (and clears the other count
// buffer), and `sort_scatter` ranks each element within its block and writes
// it out: one invocation per digit walks the block in input order and
// numbers the elements of its digit, which keeps equal digits in input
// order (stability); on llvmpipe this measured cheaper than a workgroup scan
// of packed counters (docs/performance.md, "The sort"). Where a pass follows, the scatter
// also counts the next pass's digit of each element into the block it lands
// in (integer atomics: the counts are exact in any order, so the sort stays
// deterministic), so no pass has a histogram dispatch. Twin of
// cpu::grid::sort, which gives the same order with a stable counting sort.

struct SortParams {
    n: u32,
    shift: u32,
    num_blocks: u32,
    // 1 where another pass follows: the scatter counts its digits.
    count_next: u32,
}

@group(0) @binding(0) var<uniform> sp: SortParams;
@group(0) @binding(1) var<storage, read_write> keys_in: array<u32>;
@group(0) @binding(2) var<storage, read_write> vals_in: array<u32>;
@group(0) @binding(3) var<storage, read_write> keys_out: array<u32>;
@group(0) @binding(4) var<storage, read_write> vals_out: array<u32>;
@group(0) @binding(5) var<storage, read_write> hist: array<u32>;
// The next pass's counts (the two count buffers swap each pass).
@group(0) @binding(6) var<storage, read_write> hist_next: array<atomic<u32>>;

const BLOCK: u32 = 128u;
const RADIX: u32 = 16u;

var<workgroup> partial: array<u32, 256>;
var<workgroup> digits: array<u32, 128>;
var<workgroup> block_rank: array<u32, 128>;

// One workgroup: exclusive scan of the 16 × num_blocks counts, in place.
@compute @workgroup_size(256)
fn sort_scan(@builtin(local_invocation_id) lid: vec3<u32>) {
    let len = RADIX * sp.num_blocks;
    let chunk = (len + 255u) / 256u;
    let start = min(lid.x * chunk, len);
    let end = min(start + chunk, len);
    var s = 0u;
    for (var i = start; i < end; i++) { s += hist[i]; }
    partial[lid.x] = s;
    workgroupBarrier();
    for (var off = 1u; off < 256u; off = off << 1u) {
        var v = 0u;
        if (lid.x >= off) { v = partial[lid.x - off]; }
        workgroupBarrier();
        partial[lid.x] += v;
        workgroupBarrier();
    }
    var run = partial[lid.x] - s;
    for (var i = start; i < end; i++) {
        let h = hist[i];
        hist[i] = run;
        run += h;
        // This pass's scatter fills the next pass's counts from zero.
        if (sp.count_next != 0u) { atomicStore(&hist_next[i], 0u); }
    }
}

@compute @workgroup_size(128)
fn sort_scatter(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let i = wid.x * BLOCK + lid.x;
    var d = RADIX;
    var key = 0u;
    var val = 0u;
    if (i < sp.n) {
        key = keys_in[i];
        val = vals_in[i];
        d = (key >> sp.shift) & 15u;
    }
    digits[lid.x] = d;
    workgroupBarrier();
    // One invocation per digit walks the block in order: stable ranks.
    if (lid.x < RADIX) {
        var c = 0u;
        for (var j = 0u; j < BLOCK; j++) {
            if (digits[j] == lid.x) {
                block_rank[j] = c;
                c += 1u;
            }
        }
    }
    workgroupBarrier();
    if (i < sp.n) {
        let rank = block_rank[lid.x];
        let dest = hist[d * sp.num_blocks + wid.x] + rank;
        keys_out[dest] = key;
        vals_out[dest] = val;
        if (sp.count_next != 0u) {
            let dn = (key >> (sp.shift + 4u)) & 15u;
            atomicAdd(&hist_next[dn * sp.num_blocks + dest / BLOCK], 1u);
        }
    }
}

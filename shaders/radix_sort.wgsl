// radix_sort.wgsl: stage `sort`, the middle: a stable LSD radix sort of
// (key, index) pairs, 4 bits per pass. Composed with the shader def
// SUBGROUPS where the device has subgroup operations, its workgroup scans
// take them; without, it has none, so it runs on every backend (llvmpipe
// through GL included). The two give the same integers. The first pass's digit counts
// per block of 1,024 keys come from `sort_keys` (sort_keys.wgsl), which adds
// each key as it writes it; then per pass `sort_scan` turns the digit-major
// counts into global offsets (and clears the other count buffer), and
// `sort_scatter` ranks each element within its block and writes it out.
//
// The scan takes the counts in tiles of 2,048, each loaded and stored
// coalesced and scanned in workgroup memory; with 1,024 keys a block there
// are 16 counts per 1,024 keys. Up to one tile (131,072 keys) one workgroup
// scans it (`sort_scan`); above, one workgroup a tile, in two dispatches
// (`sort_reduce`, `sort_scan_tiles`: 15,536 counts, eight tiles, at 994,032
// particles). The scatter's 128 invocations hold 8 consecutive keys each;
// a workgroup scan of their digit counts, in (digit, invocation) order,
// gives every key its rank among the block's keys of its digit, in input
// order (stability). Where a pass follows, the scatter also counts the next
// pass's digit of each element into the block it lands in (integer atomics:
// the counts are exact in any order, so the sort stays deterministic), so
// no pass has a histogram dispatch. Twin of cpu::grid::sort, which gives the
// same order with a stable counting sort.

struct SortParams {
    n: u32,
    shift: u32,
    num_blocks: u32,
    // 1 where another pass follows: the scatter counts its digits.
    count_next: u32,
}

@group(0) @binding(0) var<uniform> sp: SortParams;
@group(0) @binding(1) var<storage, read> keys_in: array<u32>;
@group(0) @binding(2) var<storage, read> vals_in: array<u32>;
@group(0) @binding(3) var<storage, read_write> keys_out: array<u32>;
@group(0) @binding(4) var<storage, read_write> vals_out: array<u32>;
@group(0) @binding(5) var<storage, read_write> hist: array<u32>;
// The next pass's counts (the two count buffers swap each pass).
@group(0) @binding(6) var<storage, read_write> hist_next: array<atomic<u32>>;
// Each tile's total (`sort_reduce`), for the tiles' scans (`sort_scan_tiles`).
@group(0) @binding(7) var<storage, read_write> tile_sums: array<u32>;

const RADIX: u32 = 16u;
const WG: u32 = 128u;            // scatter invocations
const PER: u32 = 8u;             // keys per scatter invocation
const BLOCK: u32 = 1024u;        // keys per block: WG × PER
const SCAN_WG: u32 = 256u;       // scan invocations
const SCAN_PER: u32 = 8u;        // counts per scan invocation and tile
const TILE: u32 = 2048u;         // counts per scan tile: SCAN_WG × SCAN_PER

// The scan's tile, and the scatter's digit counts, RADIX × WG: [d WG + t].
var<workgroup> counts: array<u32, 2048>;
var<workgroup> block_keys: array<u32, 1024>;
var<workgroup> sums: array<u32, 256>;

#ifdef SUBGROUPS
// An invocation's place in its subgroup, which every entry point takes and
// sets first.
struct Subgroup {
    @builtin(subgroup_invocation_id) lane: u32,
    @builtin(subgroup_size) size: u32,
    @builtin(subgroup_id) id: u32,
}

var<private> lane: u32;
var<private> lanes: u32;
var<private> subgroup: u32;

fn set_subgroup(sg: Subgroup) {
    lane = sg.lane;
    lanes = sg.size;
    subgroup = sg.id;
}

// Each subgroup's total (subgroups of 4 lanes and more: 64 in a workgroup
// of 256 at most).
var<workgroup> run_total: array<u32, 64>;

// sums[0..width) made inclusive prefix sums in place, width the
// workgroup's size (a multiple of the subgroups' size, so they are full):
// each subgroup scans the `lanes` sums from subgroup × lanes in its lanes'
// order, the first subgroup (or one invocation, where there are more
// subgroups than lanes) scans their totals, and every one adds its
// subgroup's offset. Integers: the same sums as the portable scan's.
fn scan_sums(t: u32, width: u32) {
    let i = subgroup * lanes + lane;
    let inc = subgroupInclusiveAdd(sums[i]);
    let n = width / lanes;
    if (lane == lanes - 1u) { run_total[subgroup] = inc; }
    workgroupBarrier();
    if (n <= lanes) {
        if (subgroup == 0u) {
            var v = 0u;
            if (lane < n) { v = run_total[lane]; }
            let before = subgroupExclusiveAdd(v);
            if (lane < n) { run_total[lane] = before; }
        }
    } else if (t == 0u) {
        var acc = 0u;
        for (var q = 0u; q < n; q++) {
            let x = run_total[q];
            run_total[q] = acc;
            acc += x;
        }
    }
    workgroupBarrier();
    sums[i] = inc + run_total[subgroup];
    workgroupBarrier();
}
#else
// sums[0..width) made inclusive prefix sums in place, width a multiple of
// 16: 16 invocations each scan a run of width / 16, one scans the runs'
// totals, and every one adds its run's offset. Three barriers (a
// Hillis-Steele scan takes two per doubling, and each costs a switch of
// every invocation on the software adapters). Every invocation calls it.
var<workgroup> run_total: array<u32, 16>;

fn scan_sums(t: u32, width: u32) {
    let g = width / 16u;
    if (t < 16u) {
        var acc = 0u;
        for (var q = t * g; q < t * g + g; q++) {
            acc += sums[q];
            sums[q] = acc;
        }
        run_total[t] = acc;
    }
    workgroupBarrier();
    if (t == 0u) {
        var acc = 0u;
        for (var q = 0u; q < 16u; q++) {
            let x = run_total[q];
            run_total[q] = acc;
            acc += x;
        }
    }
    workgroupBarrier();
    if (t < width) { sums[t] += run_total[t / g]; }
    workgroupBarrier();
}
#endif

// counts[0, per width) made exclusive prefix sums plus `carry`, each of the
// `width` invocations taking the run counts[per t, per t + per); returns
// their total. Every invocation calls it, after a barrier that follows the
// last write to `counts`; a barrier must follow before any reads another's
// run.
fn scan_counts(t: u32, per: u32, width: u32, carry: u32) -> u32 {
    var s = 0u;
    for (var q = 0u; q < per; q++) { s += counts[per * t + q]; }
    sums[t] = s;
    workgroupBarrier();
    scan_sums(t, width);
    var run = carry + sums[t] - s;
    for (var q = 0u; q < per; q++) {
        let c = counts[per * t + q];
        counts[per * t + q] = run;
        run += c;
    }
    return sums[width - 1u];
}

// The counts hist[base, base + TILE) (of len) made exclusive prefix sums
// plus `carry`, coalesced through workgroup memory; returns the tile's
// total. Clears the next pass's counts there.
fn scan_tile(t: u32, base: u32, len: u32, carry: u32) -> u32 {
    for (var e = 0u; e < SCAN_PER; e++) {
        let i = base + e * SCAN_WG + t;
        var h = 0u;
        if (i < len) { h = hist[i]; }
        counts[e * SCAN_WG + t] = h;
    }
    workgroupBarrier();
    let total = scan_counts(t, SCAN_PER, SCAN_WG, carry);
    workgroupBarrier();
    for (var e = 0u; e < SCAN_PER; e++) {
        let i = base + e * SCAN_WG + t;
        if (i < len) {
            hist[i] = counts[e * SCAN_WG + t];
            // This pass's scatter fills the next pass's counts from zero
            // (after the last pass, the next sort's first counts).
            atomicStore(&hist_next[i], 0u);
        }
    }
    workgroupBarrier();
    return total;
}

// The sum of every invocation's `s` (`sums` is free again when it returns).
fn workgroup_total(t: u32, s: u32) -> u32 {
    sums[t] = s;
    workgroupBarrier();
    scan_sums(t, SCAN_WG);
    let total = sums[SCAN_WG - 1u];
    workgroupBarrier();
    return total;
}

// One workgroup: exclusive scan of the 16 × num_blocks counts, in place,
// tile after tile (a sort of one tile: up to 128 blocks, 131,072 keys).
@compute @workgroup_size(256)
fn sort_scan(
    @builtin(local_invocation_id) lid: vec3<u32>,
#ifdef SUBGROUPS
    sg: Subgroup,
#endif
) {
#ifdef SUBGROUPS
    set_subgroup(sg);
#endif
    let len = RADIX * sp.num_blocks;
    var carry = 0u;
    for (var base = 0u; base < len; base += TILE) {
        carry += scan_tile(lid.x, base, len, carry);
    }
}

// Larger sorts, one workgroup a tile in two dispatches: each tile's total,
// then each tile's scan from the totals of the tiles before it.
@compute @workgroup_size(256)
fn sort_reduce(
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
#ifdef SUBGROUPS
    sg: Subgroup,
#endif
) {
#ifdef SUBGROUPS
    set_subgroup(sg);
#endif
    let t = lid.x;
    let len = RADIX * sp.num_blocks;
    var s = 0u;
    for (var e = 0u; e < SCAN_PER; e++) {
        let i = wid.x * TILE + e * SCAN_WG + t;
        if (i < len) { s += hist[i]; }
    }
    let total = workgroup_total(t, s);
    if (t == 0u) { tile_sums[wid.x] = total; }
}

@compute @workgroup_size(256)
fn sort_scan_tiles(
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
#ifdef SUBGROUPS
    sg: Subgroup,
#endif
) {
#ifdef SUBGROUPS
    set_subgroup(sg);
#endif
    let t = lid.x;
    // The totals of the tiles before this one (integers: exact in any order).
    var s = 0u;
    for (var k = t; k < wid.x; k += SCAN_WG) { s += tile_sums[k]; }
    scan_tile(t, wid.x * TILE, RADIX * sp.num_blocks, workgroup_total(t, s));
}

@compute @workgroup_size(128)
fn sort_scatter(
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
#ifdef SUBGROUPS
    sg: Subgroup,
#endif
) {
#ifdef SUBGROUPS
    set_subgroup(sg);
#endif
    let t = lid.x;
    let base = wid.x * BLOCK;
    // The block's keys into workgroup memory, coalesced.
    for (var e = 0u; e < PER; e++) {
        let i = base + e * WG + t;
        var k = 0u;
        if (i < sp.n) { k = keys_in[i]; }
        block_keys[e * WG + t] = k;
    }
    workgroupBarrier();
    // t's keys: block_keys[first, first + mine), in input order.
    let first = t * PER;
    let mine = u32(clamp(i32(sp.n) - i32(base + first), 0, i32(PER)));
    for (var d = 0u; d < RADIX; d++) {
        var c = 0u;
        for (var e = 0u; e < mine; e++) {
            if (((block_keys[first + e] >> sp.shift) & 15u) == d) { c += 1u; }
        }
        counts[d * WG + t] = c;
    }
    workgroupBarrier();
    // Exclusive scan in (digit, invocation) order: t takes counts[16t, 16t + 16).
    scan_counts(t, RADIX, WG, 0u);
    workgroupBarrier();
    // A key's rank: its digit's keys in the invocations before t, then in t's own before it.
    for (var e = 0u; e < mine; e++) {
        let key = block_keys[first + e];
        let d = (key >> sp.shift) & 15u;
        var before = 0u;
        for (var q = 0u; q < e; q++) {
            if (((block_keys[first + q] >> sp.shift) & 15u) == d) { before += 1u; }
        }
        let rank = counts[d * WG + t] - counts[d * WG] + before;
        let dest = hist[d * sp.num_blocks + wid.x] + rank;
        keys_out[dest] = key;
        vals_out[dest] = vals_in[base + first + e];
        if (sp.count_next != 0u) {
            let dn = (key >> (sp.shift + 4u)) & 15u;
            atomicAdd(&hist_next[dn * sp.num_blocks + dest / BLOCK], 1u);
        }
    }
    // The last pass leaves its counts zero for the next sort (with the
    // last scan's clearing of the other buffer, both are zero after a
    // sort, so the next cell keys count from zero with nothing cleared):
    // each block's 16 are read by its own workgroup only.
    workgroupBarrier();
    if (sp.count_next == 0u && t < RADIX) { hist[t * sp.num_blocks + wid.x] = 0u; }
}

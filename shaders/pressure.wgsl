// pressure.wgsl: stage `pressure`: pressure acceleration (eq. 2.14) with
// Monaghan's (2000) artificial stress R_ij f_ij^4, f = W(r)/W(dx), R_i =
// ε|p_i|/ρ_i² where p_i < 0 (eq. 2.17), ε₊ p_i/ρ_i² where p_i > 0 (0 in the
// paper's scheme), p/ρ² and R taken from `pterm`; with Sun et al.'s
// tensile-instability control (fluid.tensile_control) a particle with p_i < 0
// takes (p_j - p_i)/(ρ_i ρ_j) + R_ij f_ij^4 instead (ε is 0 then). In the transport-velocity
// and EDAC schemes Adami et al.'s form instead (entry point
// `pressure_transported`): a_i = (1/m_i)
// Σ_j (V_i² + V_j²) (½(A_i + A_j)·∇W - (p̃_ij - P_i) ∇W), p̃_ij = (ρ_j p_i +
// ρ_i p_j)/(ρ_i + ρ_j), A = ρ v (v̂ - v) with v̂ - v = Δt/2 a^b from `ghost`,
// and P_i EDAC's neighbourhood mean (0 otherwise), with the positive-pressure
// artificial stress where a scene sets ε₊ (none for tension), added to what
// the other stages left in `acc` in the EDAC scheme; each particle's terms are
// written first (`pressure_terms`, `pressure_bonds`), so that the pair
// sweep binds 8 storage buffers (WebGPU's default per stage). Twin of
// cpu::pressure::pressure.
#define_import_path rbc::stage::pressure
#import rbc::params::{KIND_MEMBRANE, KIND_WALL, prm}
#import rbc::buffers::{pos, vel, rho, prs, kind, pid, acc, ghost, slots, mem, edac_p, pterm, prs_terms, stress_terms, bonds}
#import rbc::kernel::{kernel_w, kernel_dwdr}
#import rbc::particles::{neighbors_of, next_neighbor, mass_of}


const NO_ID: u32 = 0xffffffffu;

// The bonded ring neighbours of slot i by id (none: NO_ID), which exert no
// pressure on a membrane node (fluid.bond_exclusion).
fn bonded_ids(i: u32) -> vec4<u32> {
    var nbr = vec4<u32>(NO_ID);
    if (kind[i] == KIND_MEMBRANE && prm.bond_exclusion > 0u) {
        let m = mem[pid[i]];
        nbr = vec4<u32>(m.prev, m.next, NO_ID, NO_ID);
        if (prm.bond_exclusion > 1u) { nbr.z = m.prev_second; nbr.w = m.next_second; }
    }
    return nbr;
}

// Whether slot j is one of the bonded neighbours `nbr` (of `bonded_ids`).
fn is_bonded(nbr: vec4<u32>, j: u32) -> bool {
    return nbr.x != NO_ID && kind[j] == KIND_MEMBRANE && any(nbr == vec4<u32>(pid[j]));
}

// Whether item i has no pressure to sum: past the end, or a wall (whose
// acceleration is zero).
fn passes_over(i: u32) -> bool {
    if (i >= prm.n) { return true; }
    if (kind[i] == KIND_WALL) {
        acc[i] = vec2<f32>(0.0, 0.0);
        return true;
    }
    return false;
}

// The paper's form, from each particle's `pterm`. With the tensile-instability
// control, where p_i < 0, i's side of each pair is (p_j - p_i)/(ρ_i ρ_j) +
// R_ij f_ij^4 = (p_j/ρ_j)(1/ρ_i) - (p_i/ρ_i)(1/ρ_j) + R_ij f_ij^4, from the
// (p/ρ, 1/ρ) that `set_pterm` writes into `pterm` then.
@compute @workgroup_size(64)
fn pressure(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (passes_over(i)) { return; }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let ui = pterm[i];
    let ti = paper_terms(ui);
    let tension = prm.tensile_control != 0u && ui.x < 0.0;
    let nbr = bonded_ids(i);
    var s = vec2<f32>(0.0, 0.0);
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && q.r_sq > 0.0 && !is_bonded(nbr, q.j)) {
            let rr = sqrt(q.r_sq);
            let uj = pterm[q.j];
            let tj = paper_terms(uj);
            let art = artificial_part(ti.y, tj.y, rr);
            var term = ti.x + tj.x + art;
            if (tension) { term = uj.x * ui.y - ui.x * uj.y + art; }
            s -= mass_of(kind[q.j]) * term * kernel_dwdr(rr, prm.h) / rr * q.r;
        }
    }
    acc[i] = s;
}

// A particle's (p/ρ², R) from its `pterm`: as it is, or, with the tensile
// control, from its (p/ρ, 1/ρ) (R = ε₊ max(p/ρ², 0), ε being 0 then).
fn paper_terms(t: vec2<f32>) -> vec2<f32> {
    if (prm.tensile_control == 0u) { return t; }
    let a = t.x * t.y;
    return vec2<f32>(a, prm.epsilon_positive * max(a, 0.0));
}

// The artificial stress's part of a pair term, R_ij f_ij^4, from each side's R.
fn artificial_part(ri: f32, rj: f32, rr: f32) -> f32 {
    if (prm.epsilon > 0.0 || prm.epsilon_positive > 0.0) {
        let f = kernel_w(rr, prm.h) / prm.w_dx;
        let f2 = f * f;
        return (ri + rj) * f2 * f2;
    }
    return 0.0;
}

// The transport-velocity and EDAC schemes' form: the stage's pipeline in
// those schemes (`gpu::layout::SCHEME_ENTRIES`), after `pressure_terms` and
// `pressure_bonds` have written every particle's terms.
@compute @workgroup_size(64)
fn pressure_transported(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (passes_over(i)) { return; }
    transported_pressure(i);
}

// Particle i's terms of the transported form: (ρ, p, V², P̄) and
// (ρ v, Δt/2 a^b), a^b from `ghost`.
fn pressure_terms_at(i: u32) {
    if (i >= prm.n) { return; }
    let r = rho[i];
    let vol = mass_of(kind[i]) / r;
    var mean = 0.0;
    if (prm.edac != 0u) { mean = edac_p[i].y; }
    prs_terms[i] = vec4<f32>(r, prs[i], vol * vol, mean);
    stress_terms[i] = vec4<f32>(r * vel[i], (0.5 * prm.dt) * ghost[i]);
}

// A membrane node's bonded ring neighbours by slot, as `bonded_ids` names
// them by id (NO_ID for none, and for every other particle).
fn pressure_bonds_at(i: u32) {
    if (i >= prm.n) { return; }
    var nbr = vec4<u32>(NO_ID);
    if (kind[i] == KIND_MEMBRANE && prm.bond_exclusion > 0u) {
        let m = mem[pid[i]];
        nbr = vec4<u32>(slots[m.prev], slots[m.next], NO_ID, NO_ID);
        if (prm.bond_exclusion > 1u) {
            nbr.z = slots[m.prev_second];
            nbr.w = slots[m.next_second];
        }
    }
    bonds[i] = nbr;
}

// The transport-velocity form (above), for a particle that is not a wall.
fn transported_pressure(i: u32) {
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let m_i = mass_of(kind[i]);
    let ti = prs_terms[i];
    let si = stress_terms[i];
    var nbr = vec4<u32>(NO_ID);
    if (kind[i] == KIND_MEMBRANE && prm.bond_exclusion > 0u) { nbr = bonds[i]; }
    var s = vec2<f32>(0.0, 0.0);
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && q.r_sq > 0.0 && !any(nbr == vec4<u32>(q.j))) {
            let d = sqrt(q.r_sq);
            let grad = kernel_dwdr(d, prm.h) / d * q.r;
            let tj = prs_terms[q.j];
            let sj = stress_terms[q.j];
            let pt = (tj.x * ti.y + ti.x * tj.y) / (ti.x + tj.x);
            let ai = si.xy * dot(si.zw, grad);
            let aj = sj.xy * dot(sj.zw, grad);
            let f = (ti.z + tj.z) * (0.5 * (ai + aj) - (pt - ti.w) * grad);
            s += f / m_i;
            if (prm.epsilon_positive > 0.0) {
                // The positive-pressure artificial stress, R = ε₊ p/ρ² where p > 0.
                let w = kernel_w(d, prm.h) / prm.w_dx;
                let w2 = w * w;
                let ri = prm.epsilon_positive * max(ti.y, 0.0) / (ti.x * ti.x);
                let rj = prm.epsilon_positive * max(tj.y, 0.0) / (tj.x * tj.x);
                s -= mass_of(kind[q.j]) * (ri + rj) * w2 * w2 * grad;
            }
        }
    }
    if (prm.edac != 0u) {
        acc[i] += s;
    } else {
        acc[i] = s;
    }
}

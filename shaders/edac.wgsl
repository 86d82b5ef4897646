// edac.wgsl: stage `edac`: the EDAC scheme's pressure rate (Ramachandran &
// Puri 2019; not in the paper's scheme), in place of the EOS:
// ṗ_i = Σ_j (ρ_i/ρ_j) c² m_j v_ij·∇_i W_ij
//     + (1/m_i) Σ_j (V_i² + V_j²) η_ij (p_i - p_j) (r_ij·∇_i W_ij)/(r² + η²),
// η_ij = 2 ν_p ρ_i ρ_j/(ρ_i + ρ_j), over every neighbour, into `edac_p.x`;
// and the neighbourhood's mean pressure (Basa, Quinlan & Lastiwka 2009)
// into `edac_p.y`. Walls get ṗ = 0 and their own pressure. Where
// prm.pressure_diffusion_across is 0 the diffusion term skips pairs of
// unlike kinds but for walls (fluid.pressure_diffusion_across). Where
// prm.edac_relaxation_rate is not 0 a cytoplasm particle's rate takes
// (c² (ρ - ρ0) - p) times it too (fluid.edac_relaxation). Twin of
// cpu::edac::edac.
#define_import_path rbc::stage::edac
#import rbc::params::{KIND_CYTOPLASM, KIND_WALL, ETA_SQ_OVER_H_SQ, prm}
#import rbc::buffers::{pos, vel, rho, prs, kind, edac_p}
#import rbc::kernel::{kernel_dwdr}
#import rbc::particles::{neighbors_of, next_neighbor, mass_of}

@compute @workgroup_size(64)
fn edac(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n) { return; }
    if (kind[i] == KIND_WALL) {
        edac_p[i] = vec2<f32>(0.0, prs[i]);
        return;
    }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let vel_i = vel[i];
    let rho_i = rho[i];
    let vol_i = mass_of(kind[i]) / rho_i;
    let vi2 = vol_i * vol_i;
    let eta2 = ETA_SQ_OVER_H_SQ * prm.h * prm.h;
    var div = 0.0;
    var lap = 0.0;
    var sum = 0.0;
    var count = 0.0;
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq) {
            sum += prs[q.j];
            count += 1.0;
            if (q.r_sq > 0.0) {
                let d = sqrt(q.r_sq);
                let dw = kernel_dwdr(d, prm.h);
                let grad = dw / d * q.r;
                div += mass_of(kind[q.j]) / rho[q.j] * dot(vel_i - vel[q.j], grad);
                let vj = mass_of(kind[q.j]) / rho[q.j];
                let eta = 2.0 * prm.pressure_diffusion * rho_i * rho[q.j] / (rho_i + rho[q.j]);
                let like = kind[q.j] == kind[i] || kind[q.j] == KIND_WALL;
                if (prm.pressure_diffusion_across == 1u || like) {
                    lap += (vi2 + vj * vj) * eta * (prs[i] - prs[q.j]) * dw * d / (d * d + eta2);
                }
            }
        }
    }
    var rate = rho_i * prm.c * prm.c * div + lap / mass_of(kind[i]);
    if (prm.edac_relaxation_rate > 0.0 && kind[i] == KIND_CYTOPLASM) {
        rate += prm.edac_relaxation_rate * (prm.c * prm.c * (rho_i - prm.rho_ref) - prs[i]);
    }
    edac_p[i] = vec2<f32>(rate, sum / count);
}

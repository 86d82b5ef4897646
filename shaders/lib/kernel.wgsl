// kernel.wgsl: the cubic spline (eq. 2.13); twin of src/physics.rs.
#define_import_path rbc::kernel

const SIGMA_2D: f32 = 0.45472840883398667; // 10 / (7π), eq. 2.13

// Cubic spline W(r, h), support 2h (eq. 2.13); twin of physics::kernel_w.
fn kernel_w(r: f32, h: f32) -> f32 {
    let s = r / h;
    var f = 0.0;
    if (s < 1.0) {
        f = 1.0 - 1.5 * s * s + 0.75 * s * s * s;
    } else if (s < 2.0) {
        let t = 2.0 - s;
        f = 0.25 * t * t * t;
    }
    return SIGMA_2D / (h * h) * f;
}

// dW/dr; twin of physics::kernel_dwdr.
fn kernel_dwdr(r: f32, h: f32) -> f32 {
    let s = r / h;
    var f = 0.0;
    if (s < 1.0) {
        f = -3.0 * s + 2.25 * s * s;
    } else if (s < 2.0) {
        let t = 2.0 - s;
        f = -0.75 * t * t;
    }
    return SIGMA_2D / (h * h * h) * f;
}

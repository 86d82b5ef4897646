//! Where the largest density error sits, observation by observation:
//! `cargo run --release --example density_where -- CASE UNTIL EVERY [key=value...]`
use rbc_sph::run::{make_backend, BackendChoice};
use rbc_sph::scene::seed;
use rbc_sph::{Plan, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::load(std::path::Path::new(&args[0]), &args[3..])?;
    let until: f64 = args[1].parse()?;
    let every: f64 = args[2].parse()?;
    let geo = seed::geometry(&scene);
    let (st, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &st, &geo);
    let dt = plan.dt;
    let h = scene.dx() * scene.file.resolution.h_over_dx;
    let rho0 = scene.file.fluid.density;
    let mut b = make_backend(BackendChoice::Cpu, &scene, geo.clone(), plan, rings.clone(), st)?;
    b.set_dt(dt);
    let mut t = 0.0;
    println!("t kind err dist/dx node |kappa|*dx  | max_membrane max_near max_away");
    while t < until - 1e-9 {
        t += every;
        let steps = ((t - b.state().time) / dt).round() as u64;
        b.advance(steps)?;
        let s = b.state().by_id();
        let nodes: Vec<usize> = (0..s.len()).filter(|&i| s.kind[i] == 2).collect();
        let ring = &rings[0];
        let nn = ring.len();
        let node = |k: usize| s.pos[ring.first_id as usize + (k % nn)];
        let kappa = |k: usize| {
            let (a, p, c) = (node(k + nn - 1), node(k), node(k + 1));
            let d1 = geo.delta(p, a);
            let d2 = geo.delta(c, p);
            let d3 = geo.delta(c, a);
            let cross = d1[0] * d2[1] - d1[1] * d2[0];
            let l = |v: [f64; 2]| (v[0] * v[0] + v[1] * v[1]).sqrt();
            2.0 * cross / (l(d1) * l(d2) * l(d3))
        };
        let (mut best, mut bi) = (0.0, 0);
        let mut mx = [0.0f64; 3];
        for i in 0..s.len() {
            if s.kind[i] == 3 { continue; }
            let e = (s.rho[i] / rho0 - 1.0).abs();
            let d = nodes.iter().map(|&j| { let r = geo.delta(s.pos[i], s.pos[j]); (r[0]*r[0]+r[1]*r[1]).sqrt() }).filter(|&x| x > 0.0).fold(f64::INFINITY, f64::min);
            let cls = if s.kind[i] == 2 { 0 } else if d < 2.0 * h { 1 } else { 2 };
            mx[cls] = mx[cls].max(e);
            if e > best { best = e; bi = i; }
        }
        let (dmin, kn) = (0..nn).map(|k| { let r = geo.delta(s.pos[bi], node(k)); ((r[0]*r[0]+r[1]*r[1]).sqrt(), k) }).fold((f64::INFINITY, 0), |a, x| if x.0 < a.0 { x } else { a });
        let dw = (0..s.len()).filter(|&j| s.kind[j]==3).map(|j| { let r = geo.delta(s.pos[bi], s.pos[j]); (r[0]*r[0]+r[1]*r[1]).sqrt() }).fold(f64::INFINITY, f64::min);
        println!("{t:.2} y={:.3} wall {:.2}dx {} {:+.4} {:.2} {} {:.3} | {:.4} {:.4} {:.4}", s.pos[bi][1], dw/scene.dx(), s.kind[bi], s.rho[bi]/rho0-1.0, dmin/scene.dx(), kn, kappa(kn).abs()*scene.dx(), mx[0], mx[1], mx[2]);
    }
    Ok(())
}

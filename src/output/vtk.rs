//! ParaView output: each observation as a VTK XML PolyData file
//! (`vtk/particles_NNNNNN.vtp`: particles as vertices with kind, velocity,
//! pressure and density; each membrane as a closed polyline) and a `.pvd`
//! index with the simulated times.

use crate::analysis::ring_polygon;
use crate::error::{Error, Result};
use crate::state::DVec2;
use crate::state::{Geometry, Ring, State};
use std::fmt::Write as _;
use std::path::Path;

fn io(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// The `.vtp` text of one state.
pub fn polydata(geo: &Geometry, rings: &[Ring], s: &State) -> String {
    let n = s.len();
    let slots = s.slots();
    let polys: Vec<Vec<DVec2>> = rings
        .iter()
        .map(|r| ring_polygon(geo, r, &slots, s))
        .collect();
    let m: usize = polys.iter().map(|p| p.len()).sum();
    let mut t = String::new();
    let _ = writeln!(t, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        t,
        r#"<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">"#
    );
    let _ = writeln!(t, "<PolyData>");
    let _ = writeln!(
        t,
        r#"<Piece NumberOfPoints="{}" NumberOfVerts="{n}" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="0">"#,
        n + m,
        polys.len()
    );
    let _ = writeln!(t, r#"<PointData Scalars="kind">"#);
    let field = |t: &mut String,
                 name: &str,
                 ty: &str,
                 comps: usize,
                 vals: &mut dyn Iterator<Item = String>| {
        let _ = writeln!(
            t,
            r#"<DataArray type="{ty}" Name="{name}" NumberOfComponents="{comps}" format="ascii">"#
        );
        for v in vals {
            t.push_str(&v);
            t.push(' ');
        }
        let _ = writeln!(t, "\n</DataArray>");
    };
    // Membrane polyline points repeat the node's data.
    let slots = &slots;
    let node_idx: Vec<usize> = rings
        .iter()
        .flat_map(|r| (0..r.len()).map(move |k| slots[r.first_id as usize + k] as usize))
        .collect();
    let all: Vec<usize> = (0..n).chain(node_idx.iter().copied()).collect();
    field(
        &mut t,
        "kind",
        "UInt32",
        1,
        &mut all.iter().map(|&i| s.kind[i].to_string()),
    );
    field(
        &mut t,
        "id",
        "UInt32",
        1,
        &mut all.iter().map(|&i| s.id[i].to_string()),
    );
    field(
        &mut t,
        "velocity",
        "Float64",
        3,
        &mut all
            .iter()
            .map(|&i| format!("{} {} 0", s.vel[i][0], s.vel[i][1])),
    );
    field(
        &mut t,
        "pressure",
        "Float64",
        1,
        &mut all.iter().map(|&i| s.p[i].to_string()),
    );
    field(
        &mut t,
        "density",
        "Float64",
        1,
        &mut all.iter().map(|&i| s.rho[i].to_string()),
    );
    let _ = writeln!(t, "</PointData>");
    let _ = writeln!(t, "<Points>");
    let pts = (0..n)
        .map(|i| s.pos[i])
        .chain(polys.iter().flatten().copied());
    field(
        &mut t,
        "Points",
        "Float64",
        3,
        &mut pts.map(|p| format!("{} {} 0", p[0], p[1])),
    );
    let _ = writeln!(t, "</Points>");
    let _ = writeln!(t, "<Verts>");
    field(
        &mut t,
        "connectivity",
        "Int64",
        1,
        &mut (0..n).map(|i| i.to_string()),
    );
    field(
        &mut t,
        "offsets",
        "Int64",
        1,
        &mut (1..=n).map(|i| i.to_string()),
    );
    let _ = writeln!(t, "</Verts>");
    let _ = writeln!(t, "<Lines>");
    let mut conn = Vec::new();
    let mut offs = Vec::new();
    let mut base = n;
    for p in &polys {
        conn.extend((0..p.len()).map(|k| (base + k).to_string()));
        conn.push(base.to_string()); // closed
        offs.push(conn.len().to_string());
        base += p.len();
    }
    field(&mut t, "connectivity", "Int64", 1, &mut conn.into_iter());
    field(&mut t, "offsets", "Int64", 1, &mut offs.into_iter());
    let _ = writeln!(t, "</Lines>");
    let _ = writeln!(t, "</Piece>\n</PolyData>\n</VTKFile>");
    t
}

/// Write one `.vtp` and rewrite the `.pvd` index of all written so far.
pub fn write_step(dir: &Path, index: usize, times: &[(usize, f64)], text: &str) -> Result<()> {
    let vdir = dir.join("vtk");
    std::fs::create_dir_all(&vdir).map_err(|e| io(&vdir, e))?;
    let path = vdir.join(format!("particles_{index:06}.vtp"));
    std::fs::write(&path, text).map_err(|e| io(&path, e))?;
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (k, t) in times {
        let _ = writeln!(
            pvd,
            r#"<DataSet timestep="{t}" part="0" file="vtk/particles_{k:06}.vtp"/>"#
        );
    }
    pvd.push_str("</Collection>\n</VTKFile>\n");
    super::write_atomic(&dir.join("particles.pvd"), pvd.as_bytes())
}

//! The particle state both backends step: structure-of-arrays, in any order,
//! each particle carrying its permanent `id`. Membrane rings refer to ids.

pub use glam::{dvec2, DVec2};
use serde::{Deserialize, Serialize};

/// What a particle is. Stored as `u32` so the same array goes to the GPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u32)]
pub enum Kind {
    /// Fluid outside every cell.
    Plasma = 0,
    /// Fluid inside a cell.
    Cytoplasm = 1,
    /// A membrane node: an SPH particle that also carries spring and bending forces.
    Membrane = 2,
    /// A wall particle (Adami et al. 2012 boundary).
    Wall = 3,
}

impl Kind {
    /// From the stored code.
    pub fn from_u32(k: u32) -> Kind {
        match k {
            0 => Kind::Plasma,
            1 => Kind::Cytoplasm,
            2 => Kind::Membrane,
            _ => Kind::Wall,
        }
    }
    /// Fluid and membrane particles move by the SPH equations; walls are prescribed.
    pub fn is_moving(self) -> bool {
        self != Kind::Wall
    }
}

/// The box: fluid in `[0, length) × [0, height]`, walls outside it.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Geometry {
    /// Periodic length along `x`.
    pub length: f64,
    /// Periodic length along `y` (when periodic) or fluid gap.
    pub height: f64,
    /// Periodic along `x`.
    pub periodic_x: bool,
    /// Periodic along `y`.
    pub periodic_y: bool,
    /// Lower corner of everything (walls included).
    pub lo: [f64; 2],
    /// Upper corner of everything (walls included).
    pub hi: [f64; 2],
}

impl Geometry {
    /// The open plane: no walls, no periodicity (membrane stages and shape
    /// metrics on rings outside any box, as the examples use them).
    pub fn unbounded() -> Geometry {
        Geometry {
            length: f64::INFINITY,
            height: f64::INFINITY,
            periodic_x: false,
            periodic_y: false,
            lo: [f64::NEG_INFINITY; 2],
            hi: [f64::INFINITY; 2],
        }
    }

    /// Minimum-image difference `a - b`.
    #[inline]
    pub fn delta(&self, a: DVec2, b: DVec2) -> DVec2 {
        let mut d = a - b;
        if self.periodic_x {
            d.x -= self.length * (d.x / self.length).round();
        }
        if self.periodic_y {
            d.y -= self.height * (d.y / self.height).round();
        }
        d
    }

    /// Put a position back into the periodic box.
    #[inline]
    pub fn wrap(&self, mut p: DVec2) -> DVec2 {
        if self.periodic_x {
            p.x -= self.length * (p.x / self.length).floor();
            if p.x >= self.length {
                p.x -= self.length;
            }
        }
        if self.periodic_y {
            p.y -= self.height * (p.y / self.height).floor();
            if p.y >= self.height {
                p.y -= self.height;
            }
        }
        p
    }
}

/// A membrane ring: nodes with consecutive ids, counter-clockwise.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Ring {
    /// Id of node 0 (the marker node).
    pub first_id: u32,
    /// Rest length of segment `k → k+1`.
    pub l0: Vec<f64>,
    /// Rest curvature at node `k` (three-point formula on the initial nodes).
    pub kappa0: Vec<f64>,
    /// Bending modulus `E_B` of this cell.
    pub eb: f64,
    /// This cell's shear modulus over the scene's `E_S` (stiffened cells).
    #[serde(default = "crate::scene::one")]
    pub shear_scale: f64,
    /// Rest perimeter.
    pub perimeter0: f64,
    /// Rest area.
    pub area0: f64,
}

impl Ring {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.l0.len()
    }
    /// A ring always has nodes.
    pub fn is_empty(&self) -> bool {
        self.l0.is_empty()
    }
}

/// All particles, structure-of-arrays.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct State {
    /// Positions.
    pub pos: Vec<DVec2>,
    /// Velocities (walls: their prescribed velocity).
    pub vel: Vec<DVec2>,
    /// Densities.
    pub rho: Vec<f64>,
    /// Pressures.
    pub p: Vec<f64>,
    /// [`Kind`] codes.
    pub kind: Vec<u32>,
    /// Permanent ids, `0..n`.
    pub id: Vec<u32>,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
}

impl State {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// `slot[id]` = index of the particle with that id.
    pub fn slots(&self) -> Vec<u32> {
        let mut s = vec![0u32; self.len()];
        for (i, &id) in self.id.iter().enumerate() {
            s[id as usize] = i as u32;
        }
        s
    }
    /// A copy ordered by id (for comparisons and outputs).
    pub fn by_id(&self) -> State {
        let slots = self.slots();
        let pick = |i: usize| slots[i] as usize;
        let n = self.len();
        State {
            pos: (0..n).map(|i| self.pos[pick(i)]).collect(),
            vel: (0..n).map(|i| self.vel[pick(i)]).collect(),
            rho: (0..n).map(|i| self.rho[pick(i)]).collect(),
            p: (0..n).map(|i| self.p[pick(i)]).collect(),
            kind: (0..n).map(|i| self.kind[pick(i)]).collect(),
            id: (0..n as u32).collect(),
            time: self.time,
            step: self.step,
        }
    }
}

//! 1-D terrain height profile h(x) with per-cell soil state and memory between passes.

use crate::soil::{SoilParams, SoilStrength};
use serde::{Deserialize, Serialize};

/// State of the top layer of a cell (below it the soil is undisturbed).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SoilState {
    Loose,
    Undisturbed,
    Compacted,
}

/// One terrain cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Surface height (m).
    pub h: f64,
    /// State of the top layer.
    pub state: SoilState,
    /// Thickness of the top (loose or compacted) layer (m); 0 for undisturbed.
    pub layer: f64,
    /// Compaction level κ ∈ [0, 1] of a compacted layer.
    pub kappa: f64,
    /// Pass number in which the cell was last compacted (compaction counts once per pass).
    pub(crate) pass_mark: u32,
}

/// Terrain geometry configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainConfig {
    pub x_min: f64,
    pub x_max: f64,
    /// Cell size (m), ≤ 0.01.
    pub cell: f64,
    /// Initial surface height z0 (m).
    pub z0: f64,
}

impl Default for TerrainConfig {
    fn default() -> Self {
        TerrainConfig {
            x_min: 0.5,
            x_max: 3.0,
            cell: 0.005,
            z0: -0.55,
        }
    }
}

/// A point of a serialised profile snapshot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProfilePoint {
    pub x: f64,
    pub height: f64,
    pub state: SoilState,
    pub compaction: f64,
}

/// Height profile and soil state.
#[derive(Clone, Debug)]
pub struct Terrain {
    pub(crate) x_min: f64,
    pub(crate) dx: f64,
    pub(crate) cells: Vec<Cell>,
    pub(crate) soil: SoilParams,
    pub(crate) z0: f64,
}

impl Terrain {
    /// Flat terrain at z0 with undisturbed soil. `cfg.cell` is clamped to ≤ 1 cm.
    pub fn new(cfg: &TerrainConfig, soil: SoilParams) -> Self {
        let dx_req = cfg.cell.clamp(1e-4, 0.01);
        let len = (cfg.x_max - cfg.x_min).max(dx_req);
        let n = (len / dx_req).ceil() as usize;
        let dx = len / n as f64;
        Terrain {
            x_min: cfg.x_min,
            dx,
            cells: vec![
                Cell {
                    h: cfg.z0,
                    state: SoilState::Undisturbed,
                    layer: 0.0,
                    kappa: 0.0,
                    pass_mark: u32::MAX,
                };
                n
            ],
            soil,
            z0: cfg.z0,
        }
    }

    pub fn soil(&self) -> &SoilParams {
        &self.soil
    }
    pub fn cell_size(&self) -> f64 {
        self.dx
    }
    pub fn len(&self) -> usize {
        self.cells.len()
    }
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }
    /// Initial surface height.
    pub fn z0(&self) -> f64 {
        self.z0
    }
    /// Centre of cell `i`.
    #[inline]
    pub fn x_of(&self, i: usize) -> f64 {
        self.x_min + (i as f64 + 0.5) * self.dx
    }
    /// Cell index containing x (clamped).
    #[inline]
    pub fn index_of(&self, x: f64) -> usize {
        let f = ((x - self.x_min) / self.dx).floor();
        (f.max(0.0) as usize).min(self.cells.len() - 1)
    }

    /// (i, t): x lies between the centres of cells i and i+1 at fraction t (clamped ends).
    #[inline]
    fn bracket(&self, x: f64) -> (usize, f64) {
        let n = self.cells.len();
        let u = (x - self.x_min) / self.dx - 0.5;
        if u <= 0.0 || n == 1 {
            return (0, 0.0);
        }
        let i = u.floor() as usize;
        if i >= n - 1 {
            return (n - 2, 1.0);
        }
        (i, u - i as f64)
    }

    /// Surface height at x, linear between cell centres (continuous in x).
    #[inline]
    pub fn height(&self, x: f64) -> f64 {
        let (i, t) = self.bracket(x);
        if self.cells.len() == 1 {
            return self.cells[0].h;
        }
        self.cells[i].h + t * (self.cells[i + 1].h - self.cells[i].h)
    }

    /// Strength of cell `i` averaged over a cut of depth `d` from its surface: the top
    /// layer (loose or compacted) weighs min(layer, d)/d, undisturbed soil the rest.
    #[inline]
    pub fn cell_strength(&self, i: usize, d: f64) -> SoilStrength {
        let c = &self.cells[i];
        let top = match c.state {
            SoilState::Undisturbed => return self.soil.undisturbed,
            SoilState::Loose => self.soil.loose,
            SoilState::Compacted => self.soil.compacted(c.kappa),
        };
        let d = d.max(1e-3);
        let f = (c.layer.min(d) / d).clamp(0.0, 1.0);
        self.soil.undisturbed.lerp(&top, f)
    }

    /// Strength at x for a cut of depth d (interpolated between cells: continuous in x).
    #[inline]
    pub fn strength(&self, x: f64, d: f64) -> SoilStrength {
        if self.cells.len() == 1 {
            return self.cell_strength(0, d);
        }
        let (i, t) = self.bracket(x);
        let a = self.cell_strength(i, d);
        if t == 0.0 {
            return a;
        }
        a.lerp(&self.cell_strength(i + 1, d), t)
    }

    /// Volume per unit width above the surface datum `z_ref` (m²), Σ (h − z_ref)·dx.
    pub fn area_above(&self, z_ref: f64) -> f64 {
        self.cells.iter().map(|c| (c.h - z_ref) * self.dx).sum()
    }

    /// Serialisable profile (x, height, state) for logs.
    pub fn snapshot(&self) -> Vec<ProfilePoint> {
        self.cells
            .iter()
            .enumerate()
            .map(|(i, c)| ProfilePoint {
                x: self.x_of(i),
                height: c.h,
                state: c.state,
                compaction: c.kappa,
            })
            .collect()
    }

    /// Removes soil of cell `i` above `z` (m of height removed).
    pub(crate) fn cut_cell(&mut self, i: usize, z: f64) -> f64 {
        let c = &mut self.cells[i];
        let dz = c.h - z;
        if dz <= 0.0 {
            return 0.0;
        }
        c.h = z;
        if c.state != SoilState::Undisturbed {
            c.layer -= dz;
            if c.layer <= 0.0 {
                c.layer = 0.0;
                c.kappa = 0.0;
                c.state = SoilState::Undisturbed;
            }
        }
        dz
    }

    /// Compacts cell `i` once per pass: κ ← κ + rate·(1 − κ), compacted layer thickness.
    pub(crate) fn compact_cell(&mut self, i: usize, pass: u32) {
        let comp = self.soil.compaction;
        let c = &mut self.cells[i];
        if c.pass_mark == pass {
            return;
        }
        c.pass_mark = pass;
        let k0 = if c.state == SoilState::Compacted {
            c.kappa
        } else {
            0.0
        };
        c.kappa = k0 + comp.rate * (1.0 - k0);
        c.layer = if c.state == SoilState::Compacted {
            c.layer.max(comp.layer)
        } else {
            comp.layer
        };
        c.state = SoilState::Compacted;
    }

    /// Deposits `dz` of loose soil on cell `i`.
    pub(crate) fn deposit_cell(&mut self, i: usize, dz: f64) {
        if dz <= 0.0 {
            return;
        }
        let c = &mut self.cells[i];
        c.h += dz;
        if c.state == SoilState::Loose {
            c.layer += dz;
        } else {
            c.state = SoilState::Loose;
            c.layer = dz;
            c.kappa = 0.0;
        }
    }

    /// Lowers cell `i` by `dz` without removing material (plastic sinkage of the floor).
    pub(crate) fn sink_cell(&mut self, i: usize, dz: f64) {
        if dz > 0.0 {
            self.cells[i].h -= dz;
        }
    }
}

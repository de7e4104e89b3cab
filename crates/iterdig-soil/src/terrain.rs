//! 1-D terrain height profile h(x) with per-cell soil state and memory between passes.

use crate::soil::{SoilParams, SoilStrength};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// State of the top layer of a cell (below it the soil is undisturbed).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SoilState {
    Loose,
    Undisturbed,
    Compacted,
}

/// One terrain cell: from the top, a loose layer (thickness `loose`, density and
/// strength of the `loose` soil), a compacted layer (thickness `layer`, level `kappa`)
/// and undisturbed soil below. Either layer may be absent (thickness 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Surface height (m).
    pub h: f64,
    /// State of the top-most layer present (derived from `loose` and `layer`).
    pub state: SoilState,
    /// Thickness of the compacted layer (m); 0 if none.
    pub layer: f64,
    /// Compaction level κ ∈ [0, 1] of the compacted layer.
    pub kappa: f64,
    /// Thickness of loose (spilled, re-deposited) soil on top (m); 0 if none.
    pub loose: f64,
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

/// Height profile and soil state: the cells change, the grid and the (shared,
/// immutable) soil parameters do not.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    pub(crate) x_min: f64,
    pub(crate) dx: f64,
    pub(crate) cells: Vec<Cell>,
    pub(crate) soil: Arc<SoilParams>,
    pub(crate) z0: f64,
}

impl Terrain {
    /// Flat terrain at z0 with undisturbed soil; cells of at most `cfg.cell` (the
    /// length is divided into whole cells). [`crate::SoilModel::new`] checks
    /// 1e-4 ≤ `cfg.cell` ≤ 0.01 m; the clamp here only keeps a direct call finite.
    pub fn new(cfg: &TerrainConfig, soil: Arc<SoilParams>) -> Self {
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
                    loose: 0.0,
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

    /// Strength of cell `i` averaged over a cut of depth `d` from its surface: the loose
    /// layer weighs min(loose, d)/d, the compacted layer the next min(layer, d − loose)/d,
    /// undisturbed soil the rest.
    #[inline]
    pub fn cell_strength(&self, i: usize, d: f64) -> SoilStrength {
        let c = &self.cells[i];
        if c.loose <= 0.0 && c.layer <= 0.0 {
            return self.soil.undisturbed;
        }
        let d = d.max(1e-3);
        let wl = c.loose.min(d);
        let wc = c.layer.min(d - wl).max(0.0);
        let u = &self.soil.undisturbed;
        let mut s = if wc > 0.0 {
            u.lerp(&self.soil.compacted(c.kappa), wc / (d - wl).max(1e-12))
        } else {
            *u
        };
        if wl > 0.0 {
            s = s.lerp(&self.soil.loose, wl / d);
        }
        s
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

    /// Density of the compacted layer at level κ (kg/m³).
    #[inline]
    fn rho_c(&self, kappa: f64) -> f64 {
        self.soil.undisturbed.density + kappa * self.soil.compaction.density_gain
    }

    /// Mass of the soil column of cell `i` above `z_ref` per unit plan area (kg/m²):
    /// ρ_loose·loose + ρ_c(κ)·layer + ρ_undisturbed·(rest down to z_ref).
    pub fn column_mass(&self, i: usize, z_ref: f64) -> f64 {
        let c = &self.cells[i];
        let rest = c.h - c.loose - c.layer - z_ref;
        self.soil.loose.density * c.loose
            + self.rho_c(c.kappa) * c.layer
            + self.soil.undisturbed.density * rest
    }

    /// Soil mass above `z_ref` per metre of section width (kg/m): Σ column_mass·dx.
    /// The material-conservation check of docs/soil.md §3.
    pub fn mass_above(&self, z_ref: f64) -> f64 {
        (0..self.cells.len())
            .map(|i| self.column_mass(i, z_ref) * self.dx)
            .sum()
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

    fn restate(c: &mut Cell) {
        if c.loose < 1e-12 {
            c.loose = 0.0;
        }
        if c.layer < 1e-12 {
            c.layer = 0.0;
            c.kappa = 0.0;
        }
        c.state = if c.loose > 0.0 {
            SoilState::Loose
        } else if c.layer > 0.0 {
            SoilState::Compacted
        } else {
            SoilState::Undisturbed
        };
    }

    /// Removes soil of cell `i` above `z`, top layers first. Returns (m of height
    /// removed, mass removed per unit plan area kg/m²).
    pub(crate) fn cut_cell(&mut self, i: usize, z: f64) -> (f64, f64) {
        let rho_l = self.soil.loose.density;
        let rho_u = self.soil.undisturbed.density;
        let rho_c = self.rho_c(self.cells[i].kappa);
        let c = &mut self.cells[i];
        let dz = c.h - z;
        if dz <= 0.0 {
            return (0.0, 0.0);
        }
        c.h = z;
        let from_l = dz.min(c.loose);
        c.loose -= from_l;
        let from_c = (dz - from_l).min(c.layer);
        c.layer -= from_c;
        let from_u = dz - from_l - from_c;
        Self::restate(c);
        (dz, rho_l * from_l + rho_c * from_c + rho_u * from_u)
    }

    /// Compacts cell `i` once per pass (the bucket bottom sliding over it / pressed by
    /// the heel). The loose soil, the compacted layer and undisturbed soil down to
    /// `compaction.layer` form one compacted layer of level κ' = κ̄ + rate·(1 − κ̄)
    /// (κ̄ the thickness-weighted level, loose and undisturbed counting 0) and density
    /// ρ_u + κ'·Δρ; its mass is conserved, so the surface settles. Returns the settlement (m).
    pub(crate) fn compact_cell(&mut self, i: usize, pass: u32) -> f64 {
        if self.cells[i].pass_mark == pass {
            return 0.0;
        }
        let comp = self.soil.compaction;
        let rho_l = self.soil.loose.density;
        let rho_u = self.soil.undisturbed.density;
        let c0 = self.cells[i];
        let rho_c0 = self.rho_c(c0.kappa);
        let t = (c0.loose + c0.layer).max(comp.layer);
        if t <= 0.0 {
            self.cells[i].pass_mark = pass;
            return 0.0;
        }
        let m = rho_l * c0.loose + rho_c0 * c0.layer + rho_u * (t - c0.loose - c0.layer);
        let kbar = c0.kappa * c0.layer / t;
        let mut k = kbar + comp.rate * (1.0 - kbar);
        if comp.density_gain > 0.0 {
            // never heave: the new layer is at least as dense as the material it replaces
            k = k.max(((m / t - rho_u) / comp.density_gain).min(1.0));
        }
        let t_new = (m / self.rho_c(k)).min(t);
        let c = &mut self.cells[i];
        c.pass_mark = pass;
        c.h -= t - t_new;
        c.loose = 0.0;
        c.layer = t_new;
        c.kappa = k;
        Self::restate(c);
        t - t_new
    }

    /// Deposits `dz` of loose soil on cell `i`.
    pub(crate) fn deposit_cell(&mut self, i: usize, dz: f64) {
        if dz <= 0.0 {
            return;
        }
        let c = &mut self.cells[i];
        c.h += dz;
        c.loose += dz;
        Self::restate(c);
    }

    /// Deposits loose soil of mass `m` (kg per metre of width) over cells j0..=j1 with
    /// tent-shaped weights (no steps in the profile); with `relax`, slopes steeper than
    /// the angle of repose then avalanche. Returns the mass deposited.
    pub(crate) fn deposit_mass(&mut self, j0: usize, j1: usize, m: f64, relax: bool) -> f64 {
        if m <= 0.0 {
            return 0.0;
        }
        let (j0, j1) = (j0.min(j1), j0.max(j1).min(self.cells.len() - 1));
        let n = j1 - j0 + 1;
        let tent = |k: usize| 1.0 - (2.0 * (k as f64 + 0.5) / n as f64 - 1.0).abs();
        let wsum: f64 = (0..n).map(tent).sum();
        let rho_l = self.soil.loose.density;
        for k in 0..n {
            let dz = m * tent(k) / (wsum * rho_l * self.dx);
            self.deposit_cell(j0 + k, dz);
        }
        if relax {
            self.relax_loose(j0, j1);
        }
        m
    }

    /// Avalanching of loose soil: wherever a cell's surface stands higher above a
    /// neighbour than dx·tan φ_loose (angle of repose) the excess LOOSE soil slides down
    /// to the neighbour (half the excess per exchange, which puts the pair at the angle
    /// of repose; mass conserved), over cells j0..=j1 widened as needed. Sweeps
    /// alternate in direction (a sweep carries an avalanche all the way down one flank)
    /// and run until no exchange moves more than 1e-9 m: the result is a surface on which
    /// no loose soil stands steeper than φ_loose (docs/soil.md §3, "Angle of repose").
    /// Each exchange lowers the potential energy, so the sweeps end. Undisturbed and
    /// compacted soil (cohesive, holds a vertical cut) never slides.
    pub(crate) fn relax_loose(&mut self, j0: usize, j1: usize) {
        let n = self.cells.len();
        if n < 2 {
            return;
        }
        let slope = self.dx * self.soil.loose.phi.tan();
        let (mut a, mut b) = (j0.min(n - 1), j1.min(n - 1));
        let mut forward = true;
        loop {
            let mut moved = false;
            let (lo, hi) = (a.saturating_sub(1), (b + 1).min(n - 1));
            for k in lo..hi {
                let i = if forward { k } else { lo + hi - 1 - k };
                let (hl, hr) = (self.cells[i].h, self.cells[i + 1].h);
                let diff = hl - hr;
                let (src, dst) = if diff > slope {
                    (i, i + 1)
                } else if -diff > slope {
                    (i + 1, i)
                } else {
                    continue;
                };
                let dz = (0.5 * (diff.abs() - slope)).min(self.cells[src].loose);
                if dz <= 1e-9 {
                    continue;
                }
                let c = &mut self.cells[src];
                c.h -= dz;
                c.loose -= dz;
                Self::restate(c);
                self.deposit_cell(dst, dz);
                moved = true;
                a = a.min(dst);
                b = b.max(dst);
            }
            if !moved {
                break;
            }
            forward = !forward;
        }
    }

    /// Largest excess (m per cell) of a loose slope over the angle of repose that loose
    /// soil could still lower: max over neighbour pairs of
    /// min(|h_i − h_{i+1}| − dx·tan φ_loose, 2·loose of the higher cell), 0 if none (a
    /// step of cohesive soil under it may stand). The avalanche (`relax_loose`) brings it
    /// below 2e-9 m over the cells it treats.
    pub fn loose_slope_excess(&self) -> f64 {
        let slope = self.dx * self.soil.loose.phi.tan();
        self.cells
            .windows(2)
            .filter_map(|w| {
                let (hi, lo) = if w[0].h >= w[1].h {
                    (w[0], w[1])
                } else {
                    (w[1], w[0])
                };
                (hi.loose > 0.0).then_some((hi.h - lo.h - slope).min(2.0 * hi.loose))
            })
            .fold(0.0, f64::max)
    }

    /// Plastic sinkage `dz` of the floor of cell `i` under the heel, mass conserved: the
    /// compacted layer (at least `compaction.layer` or 2·dz thick) is densified up to
    /// κ = 1; what cannot be densified is displaced (lateral flow). Returns the displaced
    /// mass per unit plan area (kg/m²), which the caller heaves up next to the footing.
    pub(crate) fn sink_cell(&mut self, i: usize, dz: f64) -> f64 {
        if dz <= 0.0 {
            return 0.0;
        }
        let comp = self.soil.compaction;
        let rho_l = self.soil.loose.density;
        let rho_u = self.soil.undisturbed.density;
        let c0 = self.cells[i];
        let t = (c0.loose + c0.layer).max(comp.layer).max(2.0 * dz);
        let m =
            rho_l * c0.loose + self.rho_c(c0.kappa) * c0.layer + rho_u * (t - c0.loose - c0.layer);
        let t_new = t - dz;
        let rho_new = m / t_new;
        let c = &mut self.cells[i];
        c.h -= dz;
        let mut displaced = 0.0;
        if rho_new < rho_u {
            // loose soil pressed, still lighter than undisturbed: part stays loose on top
            let tl = ((rho_u * t_new - m) / (rho_u - rho_l).max(1e-9)).clamp(0.0, t_new);
            c.loose = tl;
            c.layer = t_new - tl;
            c.kappa = 0.0;
        } else {
            let k = if comp.density_gain > 0.0 {
                ((rho_new - rho_u) / comp.density_gain).min(1.0)
            } else {
                0.0
            };
            let rho_k = rho_u + k * comp.density_gain;
            displaced = (m - rho_k * t_new).max(0.0);
            c.loose = 0.0;
            c.layer = t_new;
            c.kappa = k;
        }
        Self::restate(c);
        displaced
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A heap of loose soil of section A (m² per width) dumped on a flat cohesive floor
    /// avalanches to the triangle at the angle of repose: height √(A·tan φ_l), flanks
    /// at φ_l (the analytic pile), mass conserved. `relax_loose` used to stop after 400 sweeps
    /// of half-excess exchanges (a diffusion that needs of the order of (base/dx)²
    /// sweeps) and left this pile at 0.613 m with 69.4° flanks; run to convergence it gives
    /// 0.3261 m and 28.0°.
    #[test]
    fn a_dumped_heap_slumps_to_the_triangle_at_the_angle_of_repose() {
        let soil = Arc::new(SoilParams::default());
        let cfg = TerrainConfig {
            x_min: -2.0,
            x_max: 2.0,
            cell: 0.005,
            z0: 0.0,
        };
        let mut t = Terrain::new(&cfg, soil.clone());
        let m0 = t.mass_above(-1.0);
        let area = 0.2;
        let j = t.index_of(0.0);
        t.deposit_mass(j - 10, j + 10, area * soil.loose.density, true);
        let tan = soil.loose.phi.tan();
        let h_top = t
            .cells
            .iter()
            .map(|c| c.h)
            .fold(f64::NEG_INFINITY, f64::max);
        let h_oracle = (area * tan).sqrt();
        let steepest = t
            .cells
            .windows(2)
            .filter(|w| w[0].loose.max(w[1].loose) > 0.0)
            .map(|w| ((w[0].h - w[1].h).abs() / t.dx).atan().to_degrees())
            .fold(0.0, f64::max);
        println!(
            "heap top {h_top:.4} m (triangle {h_oracle:.4} m), steepest loose flank {steepest:.1}° \
             (φ_l {:.1}°), excess {:.3e} m",
            soil.loose.phi.to_degrees(),
            t.loose_slope_excess()
        );
        assert!(
            (h_top - h_oracle).abs() <= 2.0 * t.dx * tan,
            "heap top {h_top} m, angle-of-repose triangle {h_oracle} m"
        );
        assert!(t.loose_slope_excess() <= 2e-9, "{}", t.loose_slope_excess());
        let m1 = t.mass_above(-1.0);
        assert!((m1 - m0 - area * soil.loose.density).abs() <= 1e-9 * m1);
    }
}

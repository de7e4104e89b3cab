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
    /// of repose; mass conserved), over cells j0..=j1, the window widened to every cell
    /// that receives soil. Sweeps alternate in direction (a sweep carries an avalanche
    /// all the way down one flank) and run until no exchange moves more than 1e-9 m: the
    /// result is a surface on which no loose soil stands steeper than φ_loose within the
    /// window (docs/soil.md §3, "Angle of repose"). Each exchange lowers the potential
    /// energy, so the sweeps end. Undisturbed and compacted soil (cohesive, holds a
    /// vertical cut) never slides.
    ///
    /// The exchanges are a Gauss–Seidel iteration of a diffusion: a heap W cells wide
    /// needs of the order of W² sweeps (139 535 sweeps over 362 cells for a clay site's
    /// worst heap). Once [`STABLE_SWEEPS`] sweeps have repeated one pattern of exchanges,
    /// the avalanche jumps to that pattern's limit (`project_pattern`); the sweeps that
    /// follow check it, carry on where it did not apply, and end the avalanche by the same
    /// test. Avalanches that end sooner are exchanged cell by cell only, as before.
    /// Returns how many chains of exchanges jumped to their limit.
    pub(crate) fn relax_loose(&mut self, j0: usize, j1: usize) -> usize {
        let n = self.cells.len();
        if n < 2 {
            return 0;
        }
        let slope = self.dx * self.soil.loose.phi.tan();
        let mut w = SweepWindow {
            a: j0.min(n - 1),
            b: j1.min(n - 1),
            forward: true,
        };
        // the exchanges of the last sweep each way, and their signatures
        let mut seen = [vec![Flow::Still; n - 1], vec![Flow::Still; n - 1]];
        let (mut signature, mut stable, mut jumps) = ([0, 0], 0, 0);
        loop {
            let way = usize::from(!w.forward);
            let Some(sig) = self.exchange_sweep(&mut w, slope, &mut seen[way]) else {
                return jumps;
            };
            if sig == signature[way] {
                stable += 1;
            } else {
                (signature[way], stable) = (sig, 0);
            }
            if stable >= STABLE_SWEEPS {
                jumps += self.project_pattern(slope, &seen);
                stable = 0;
            }
        }
    }

    /// The avalanche by sweeps alone, first sweep `forward` or not: the reference the
    /// projection step is checked against.
    #[cfg(test)]
    fn relax_loose_by_sweeps(&mut self, j0: usize, j1: usize, forward: bool) {
        let n = self.cells.len();
        let slope = self.dx * self.soil.loose.phi.tan();
        let mut w = SweepWindow {
            a: j0.min(n - 1),
            b: j1.min(n - 1),
            forward,
        };
        let mut seen = vec![Flow::Still; n - 1];
        while self.exchange_sweep(&mut w, slope, &mut seen).is_some() {}
    }

    /// One sweep of half-excess exchanges over the window's pairs (widening it to every
    /// cell that receives soil), recording in `seen` how each pair exchanged. Returns
    /// `None` if it moved nothing (the avalanche has ended), else a signature of its
    /// pattern (which pairs exchanged, which way, whether the giving cell ran out).
    fn exchange_sweep(
        &mut self,
        w: &mut SweepWindow,
        slope: f64,
        seen: &mut [Flow],
    ) -> Option<u64> {
        let n = self.cells.len();
        let mut signature: Option<u64> = None;
        let (lo, hi) = (w.a.saturating_sub(1), (w.b + 1).min(n - 1));
        // the window only widens: every pair this array marked lies in lo..hi
        seen[lo..hi].fill(Flow::Still);
        for k in lo..hi {
            let i = if w.forward { k } else { lo + hi - 1 - k };
            let diff = self.cells[i].h - self.cells[i + 1].h;
            let (src, dst) = if diff > slope {
                (i, i + 1)
            } else if -diff > slope {
                (i + 1, i)
            } else {
                continue;
            };
            let half = 0.5 * (diff.abs() - slope);
            let dz = half.min(self.cells[src].loose);
            if dz <= 1e-9 {
                continue;
            }
            let c = &mut self.cells[src];
            c.h -= dz;
            c.loose -= dz;
            Self::restate(c);
            self.deposit_cell(dst, dz);
            w.a = w.a.min(dst);
            w.b = w.b.max(dst);
            seen[i] = match (dst > src, dz < half) {
                (true, false) => Flow::Right,
                (false, false) => Flow::Left,
                (true, true) => Flow::RightEmptied,
                (false, true) => Flow::LeftEmptied,
            };
            let key = exchange_key(i, seen[i]);
            signature = Some(signature.unwrap_or(0).wrapping_add(key));
        }
        w.forward = !w.forward;
        signature
    }

    /// Jumps to the limit of the sweeps' exchanges once their pattern holds (the same
    /// pairs exchange, the same way, sweep after sweep). Each exchange moves soil along
    /// its pair, e_i − e_{i+1}, and solves one linear equation: h_i − h_{i+1} = ±s where
    /// it moves half the excess, h = base of the giving cell where that cell runs out. On
    /// a fixed pattern the sweeps are thus Kaczmarz's method (oblique where a cell runs
    /// out) and tend to the one profile that differs from the present one by moves along
    /// the pattern's pairs and solves all its equations (Kaczmarz, "Angenäherte Auflösung
    /// von Systemen linearer Gleichungen", 1937). `pattern_limit` computes it chain by
    /// chain; it is applied only where it moves soil downhill across every pair and
    /// leaves no cell below its cohesive base, and the sweeps that follow check it.
    /// Returns how many chains it moved.
    fn project_pattern(&mut self, slope: f64, seen: &[Vec<Flow>; 2]) -> usize {
        let n = self.cells.len();
        let x: Vec<f64> = self.cells.iter().map(|c| c.h).collect();
        let base: Vec<f64> = self.cells.iter().map(|c| c.h - c.loose).collect();
        let mut pattern = vec![Flow::Still; n - 1];
        for (i, p) in pattern.iter_mut().enumerate() {
            *p = match (seen[0][i], seen[1][i]) {
                (Flow::Still, f) | (f, Flow::Still) => f,
                (f, g) if f == g => f,
                // the two ways disagree: the pattern has not settled here
                _ => return 0,
            };
        }
        let mut y = x.clone();
        let mut moved = 0;
        let mut i = 0;
        while i < n - 1 {
            if pattern[i] == Flow::Still {
                i += 1;
                continue;
            }
            let c0 = i;
            while i < n - 1 && pattern[i] != Flow::Still {
                i += 1;
            }
            let c1 = i; // cells c0..=c1
            if pattern_limit(
                &x[c0..=c1],
                &base[c0..=c1],
                &pattern[c0..c1],
                slope,
                &mut y[c0..=c1],
            ) {
                for k in c0..=c1 {
                    let c = &mut self.cells[k];
                    if y[k] != x[k] {
                        c.loose = (y[k] - base[k]).max(0.0);
                        c.h = base[k] + c.loose;
                        Self::restate(c);
                    }
                }
                moved += 1;
            }
        }
        moved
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

/// Sweeps that repeat the pattern of exchanges of the sweep two before (the same way)
/// after which the avalanche jumps to the pattern's limit. Measured on the 919 avalanches
/// of three clay-bricks-roots sites (docs/soil.md §3, "Cost"): 64 sweeps make the
/// avalanche 8× faster but move 37 % of the calls by more than 10 µm and ten times the
/// sweeps' own order spread (a heap's peak still drifting when the pattern looked
/// settled); 256 make it 6× faster and move 8.6 %; 512, 4.3× and 3.4 %.
const STABLE_SWEEPS: usize = 256;

/// The key of one exchange in a sweep's signature: Fibonacci hashing of (pair, kind)
/// (Knuth, "The Art of Computer Programming" vol. 3, §6.4), summed over the sweep.
fn exchange_key(pair: usize, flow: Flow) -> u64 {
    ((4 * pair as u64) + flow as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

/// The avalanche's window of cells a..=b (its pairs reach one cell beyond each end) and
/// the direction of its next sweep.
struct SweepWindow {
    a: usize,
    b: usize,
    forward: bool,
}

/// How a sweep exchanged soil across the pair of cells (i, i+1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Flow {
    /// No exchange.
    Still = 0,
    /// Half the excess from i down to i+1: h_i − h_{i+1} = s after it.
    Right = 1,
    /// Half the excess from i+1 down to i: h_{i+1} − h_i = s after it.
    Left = 2,
    /// From i down to i+1, all of i's loose soil: h_i = base_i after it.
    RightEmptied = 3,
    /// From i+1 down to i, all of i+1's loose soil: h_{i+1} = base_{i+1} after it.
    LeftEmptied = 4,
}

/// The limit of a chain of exchanges (cells 0..=m of the slices, `flow[p]` the exchange
/// across cells p, p+1, none `Still`): the profile `y` = `x` moved along the chain's
/// pairs that solves every pair's equation. A pair whose giving cell runs out pins that
/// cell at its base and splits the chain into segments joined by slope equations; a
/// segment holding one pinned cell is fixed by it, and the one segment that holds none
/// takes the rest of the chain's soil (the moves conserve it). Returns false, leaving
/// `y` untouched, where the pattern is not one the sweeps can settle on: a segment with
/// two pins or more than one free segment (the equations are singular), soil carried
/// uphill across a pair, a cell below its base, an emptied cell that would not pass its
/// soil on (its pair no steeper than s).
fn pattern_limit(x: &[f64], base: &[f64], flow: &[Flow], slope: f64, y: &mut [f64]) -> bool {
    let m = flow.len();
    // segments [start, end] of cells joined by slope equations
    let mut segments: Vec<(usize, usize, Option<usize>)> = Vec::new();
    let mut start = 0;
    for (p, f) in flow.iter().enumerate() {
        if matches!(f, Flow::RightEmptied | Flow::LeftEmptied) {
            segments.push((start, p, None));
            start = p + 1;
        }
    }
    segments.push((start, m, None));
    for (p, f) in flow.iter().enumerate() {
        let pinned = match f {
            Flow::RightEmptied => p,
            Flow::LeftEmptied => p + 1,
            _ => continue,
        };
        let seg = segments
            .iter_mut()
            .find(|s| s.0 <= pinned && pinned <= s.1)
            .unwrap();
        if seg.2.is_some() {
            return false;
        }
        seg.2 = Some(pinned);
    }
    if segments.iter().filter(|s| s.2.is_none()).count() > 1 {
        return false;
    }
    // each segment's shape: q_k relative to its first cell
    let mut q = vec![0.0; m + 1];
    for &(s0, s1, _) in &segments {
        for k in s0..s1 {
            let drop = match flow[k] {
                Flow::Right => slope,
                Flow::Left => -slope,
                _ => unreachable!("a segment's pairs hold slope equations"),
            };
            q[k + 1] = q[k] - drop;
        }
    }
    let mut out = vec![0.0; m + 1];
    let mut free = None;
    let mut fixed_sum = 0.0;
    for (j, &(s0, s1, pin)) in segments.iter().enumerate() {
        if let Some(k) = pin {
            let offset = base[k] - q[k];
            for c in s0..=s1 {
                out[c] = offset + q[c];
                fixed_sum += out[c];
            }
        } else {
            free = Some(j);
        }
    }
    let total: f64 = x.iter().sum();
    if let Some(j) = free {
        let (s0, s1, _) = segments[j];
        let shape: f64 = q[s0..=s1].iter().sum();
        let offset = (total - fixed_sum - shape) / (s1 - s0 + 1) as f64;
        for c in s0..=s1 {
            out[c] = offset + q[c];
        }
    } else if (total - fixed_sum).abs() > 1e-12 {
        return false;
    }
    // checks: downhill fluxes, no cell below its base, emptied cells pass their soil on
    let mut flux = 0.0;
    for p in 0..m {
        flux += x[p] - out[p];
        let (downhill, emptied_drop) = match flow[p] {
            Flow::Right => (flux, None),
            Flow::Left => (-flux, None),
            Flow::RightEmptied => (flux, Some(out[p] - out[p + 1])),
            Flow::LeftEmptied => (-flux, Some(out[p + 1] - out[p])),
            Flow::Still => unreachable!(),
        };
        if downhill < -1e-13 || emptied_drop.is_some_and(|d| d <= slope) {
            return false;
        }
    }
    if out.iter().zip(base).any(|(&o, &b)| o < b - 1e-12) {
        return false;
    }
    y.copy_from_slice(&out);
    true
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

    /// Four avalanches of the kinds a pass makes (docs/soil.md §3, "Cost"), each from
    /// the same start three ways: sweeps only, first sweep forward (the reference) and
    /// backward (the sweeps' own spread: which of the stable surfaces they stop on
    /// depends on their order), and `relax_loose` with its projection steps.
    fn avalanche_cases() -> Vec<(&'static str, Terrain, usize, usize)> {
        let soil = Arc::new(SoilParams::default());
        let cfg = TerrainConfig {
            x_min: 0.5,
            x_max: 3.0,
            cell: 0.005,
            z0: -0.55,
        };
        let rho = soil.loose.density;
        let fresh = || Terrain::new(&cfg, soil.clone());
        let mut cases = Vec::new();
        // a tent of 0.1 m² on the flat floor
        let t = fresh();
        let j = t.index_of(1.75);
        let mut u = t.clone();
        u.deposit_mass(j - 40, j + 40, 0.1 * rho, false);
        cases.push(("tent on a flat floor", u, j - 40, j + 40));
        // the end-of-pass dump against the section's closed end at x_min
        let mut u = t.clone();
        u.deposit_mass(0, 150, 0.17 * rho, false);
        cases.push(("tent against the closed end", u, 0, 150));
        // a tent at the edge of a trench cut 0.3 m deep in cohesive soil: loose soil runs
        // over the edge, which it leaves bare
        let mut u = t.clone();
        let (k0, k1) = (u.index_of(1.5), u.index_of(2.5));
        for k in k0..=k1 {
            u.cut_cell(k, -0.85);
        }
        u.deposit_mass(k0 - 60, k0 + 10, 0.05 * rho, false);
        cases.push(("tent at a trench's edge", u, k0 - 60, k0 + 10));
        // a small spill near the top of a loose heap already at the angle of repose
        let mut u = t.clone();
        u.deposit_mass(j - 20, j + 20, 0.12 * rho, true);
        let top = (0..u.len())
            .max_by(|&a, &b| u.cells[a].h.total_cmp(&u.cells[b].h))
            .unwrap();
        u.deposit_mass(top + 5, top + 12, 0.004 * rho, false);
        cases.push((
            "spill on a heap at the angle of repose",
            u,
            top + 5,
            top + 12,
        ));
        cases
    }

    fn max_dh(a: &Terrain, b: &Terrain) -> f64 {
        a.cells
            .iter()
            .zip(&b.cells)
            .map(|(p, q)| (p.h - q.h).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_projection_steps_end_where_the_sweeps_do() {
        for (what, start, j0, j1) in avalanche_cases() {
            let mut fwd = start.clone();
            fwd.relax_loose_by_sweeps(j0, j1, true);
            let mut bwd = start.clone();
            bwd.relax_loose_by_sweeps(j0, j1, false);
            let mut fast = start.clone();
            let jumps = fast.relax_loose(j0, j1);
            let (spread, off) = (max_dh(&fwd, &bwd), max_dh(&fwd, &fast));
            let m = |t: &Terrain| t.cells.iter().map(|c| c.h).sum::<f64>();
            let dm = m(&fast) - m(&start);
            println!(
                "{what}: {jumps} jumps, projection vs sweeps {off:.3e} m, sweeps fwd vs bwd \
                 {spread:.3e} m, mass {dm:.1e} m, excess {:.1e} m",
                fast.loose_slope_excess()
            );
            assert!(jumps > 0, "{what}: the avalanche never jumped");
            // Measured (STABLE_SWEEPS = 256): projection vs sweeps 2.4e-7, 9.2e-6, 7.3e-8 and
            // 1.0e-5 m over the four cases; the sweeps' own order spread 3.3e-7, 1.9e-6,
            // 2.2e-5 and 2.5e-5 m. A wrong limit (an offset, a segment's soil) moves mm.
            assert!(off <= 2e-5, "{what}: {off:.3e} m from the sweeps' surface");
            assert!(dm.abs() <= 1e-11, "{what}: mass changed by {dm:e} m");
            assert!(fast.loose_slope_excess() <= 2e-9, "{what}: not at rest");
        }
    }

    /// The limit of a chain in which a cell runs out, by hand: soil flows from cell 0
    /// over cell 1, which it leaves bare, down to cell 2. Cells 0–1 form the segment
    /// pinned at cell 1's base (h_0 = base_1 + s, h_1 = base_1), cell 2 takes the rest.
    /// A chain whose limit would carry soil uphill, or empty a cell below its base, is
    /// refused and left alone.
    #[test]
    fn a_chain_through_an_emptied_cell_has_its_limit_by_hand() {
        let s = 0.01;
        let x = [1.00, 0.90, 0.20];
        let base = [0.50, 0.80, 0.10];
        let mut y = [0.0; 3];
        assert!(pattern_limit(
            &x,
            &base,
            &[Flow::Right, Flow::RightEmptied],
            s,
            &mut y
        ));
        let want = [0.81, 0.80, 2.10 - 0.81 - 0.80];
        for (k, (g, w)) in y.iter().zip(want).enumerate() {
            assert!((g - w).abs() <= 1e-15, "cell {k}: {g} against {w}");
        }
        // the same chain read uphill: its limit would move soil from 2 up to 1
        let mut y = [0.0; 3];
        assert!(!pattern_limit(
            &x,
            &base,
            &[Flow::Left, Flow::LeftEmptied],
            s,
            &mut y
        ));
        assert_eq!(y, [0.0; 3], "a refused limit leaves y untouched");
        // two cells that run out in one segment: singular, refused
        let flows = [Flow::LeftEmptied, Flow::Right, Flow::RightEmptied];
        let mut y = [0.0; 4];
        assert!(!pattern_limit(
            &[1.0, 1.2, 1.1, 0.2],
            &[0.9, 1.0, 1.0, 0.1],
            &flows,
            s,
            &mut y
        ));
    }

    /// Random avalanches on random ground (a trench cut in cohesive soil, an old loose
    /// heap at rest, a new tent of loose soil anywhere): the projection steps conserve
    /// the soil, never move cohesive soil or leave a cell with negative loose soil, and
    /// end near the sweeps' own surface. Measured (release): the largest difference from
    /// sweeping to the end is 2.8e-5 m over the 24 cases run here, 9.9e-5 m over 256 at
    /// this seed and 2.6e-4 m over 256 at a random one; the bound, 2 mm, is 8× the largest,
    /// against the 0.1–0.3 m by which a wrong limit moves the surface (the rejected
    /// schemes of docs/soil.md §3).
    mod random {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #![proptest_config(ProptestConfig { cases: 24, rng_seed: proptest::test_runner::RngSeed::Fixed(22), ..ProptestConfig::default() })]
            #[test]
            fn avalanches_conserve_soil_and_end_near_the_sweeps(
                depth in 0.0..0.4f64,
                trench_at in 1.0..2.2f64,
                old_at in 0.7..2.8f64,
                old_area in 0.0..0.1f64,
                new_at in 0.6..2.9f64,
                new_area in 0.005..0.12f64,
                half_width in 5usize..80,
            ) {
                let soil = Arc::new(SoilParams::default());
                let cfg = TerrainConfig { x_min: 0.5, x_max: 3.0, cell: 0.005, z0: -0.55 };
                let rho = soil.loose.density;
                let mut t = Terrain::new(&cfg, soil.clone());
                let (k0, k1) = (t.index_of(trench_at), t.index_of(trench_at + 0.6));
                for k in k0..=k1 {
                    t.cut_cell(k, -0.55 - depth);
                }
                let j = t.index_of(old_at);
                t.deposit_mass(j.saturating_sub(20), j + 20, old_area * rho, true);
                let j = t.index_of(new_at);
                let (j0, j1) = (j.saturating_sub(half_width), (j + half_width).min(t.len() - 1));
                t.deposit_mass(j0, j1, new_area * rho, false);
                let mut sweeps = t.clone();
                sweeps.relax_loose_by_sweeps(j0, j1, true);
                let mut fast = t.clone();
                fast.relax_loose(j0, j1);
                let sum = |u: &Terrain| u.cells.iter().map(|c| c.h).sum::<f64>();
                prop_assert!((sum(&fast) - sum(&t)).abs() <= 1e-10, "soil not conserved");
                for (k, (a, b)) in fast.cells.iter().zip(&t.cells).enumerate() {
                    prop_assert!(a.loose >= 0.0, "cell {} loose {}", k, a.loose);
                    prop_assert!(((a.h - a.loose) - (b.h - b.loose)).abs() <= 1e-12,
                        "cell {}: cohesive soil moved", k);
                }
                let off = max_dh(&fast, &sweeps);
                println!("off {off:.3e}");
                prop_assert!(off <= 2e-3, "{:.3e} m from the sweeps' surface", off);
            }
        }
    }
}

use iterdig_soil::inclusions::{generate, ROOT_STIFFNESS};
use iterdig_soil::*;
use proptest::prelude::*;

const Z0: f64 = -0.55;
const W: f64 = 0.45;

fn soil_no_inclusions(name: &str) -> SoilParams {
    let mut s = load_preset(name).unwrap();
    s.inclusions.rate = 0.0;
    s
}

fn sim_with(soil: SoilParams) -> SoilSim {
    SoilSim::new(soil, &TerrainConfig::default(), BucketParams::default(), 7).unwrap()
}

/// The soil `preset` without random inclusions but one intact inclusion of `kind` at
/// x = 1.5 m, 0.1 m below the surface (radius m, strength N, mass kg).
fn with_inclusion(
    preset: &str,
    kind: InclusionType,
    radius: f64,
    strength: f64,
    mass: f64,
) -> SoilSim {
    let mut s = sim_with(soil_no_inclusions(preset));
    s.set_inclusions(vec![Inclusion {
        kind,
        x: 1.5,
        z: Z0 - 0.1,
        radius,
        strength,
        mass,
        status: InclusionStatus::Intact,
    }]);
    s
}

/// clay-bricks-roots with `rate` inclusions per m² on the default terrain, site `seed`.
fn clay_with_inclusions(rate: f64, seed: u64) -> SoilSim {
    let mut soil = load_preset("clay-bricks-roots").unwrap();
    soil.inclusions.rate = rate;
    SoilSim::new(
        soil,
        &TerrainConfig::default(),
        BucketParams::default(),
        seed,
    )
    .unwrap()
}

fn tool(x: f64, z: f64, vx: f64, vz: f64) -> ToolState {
    ToolState {
        tip: [x, z],
        tip_vel: [vx, vz],
        rake: 50f64.to_radians(),
    }
}

/// Drags the edge along a straight line from (x0, z0) to (x1, z1) at 0.3 m/s with a
/// 10 ms control period.
fn drag_line(s: &mut SoilSim, p0: [f64; 2], p1: [f64; 2]) {
    let len = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt();
    let n = (len / 0.003).ceil() as usize;
    let v = [0.3 * (p1[0] - p0[0]) / len, 0.3 * (p1[1] - p0[1]) / len];
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let x = p0[0] + t * (p1[0] - p0[0]);
        let z = p0[1] + t * (p1[1] - p0[1]);
        s.advance(&tool(x, z, v[0], v[1]), 0.01);
    }
}

#[test]
fn removal_leaves_edge_height_and_conserves_mass() {
    let mut s = sim_with(soil_no_inclusions("sandy-clay-loam"));
    let zr = -2.0;
    let m0 = s.terrain().mass_above(zr) * W;
    let ze = Z0 - 0.1;
    // short cut, bucket not full: the floor is left at the edge height
    drag_line(&mut s, [2.5, ze], [2.2, ze]);
    let t = s.terrain();
    for (i, c) in t.cells().iter().enumerate() {
        let x = t.x_of(i);
        if (2.21..2.40).contains(&x) {
            // compaction settles the floor by a few mm at most (mass conserved)
            assert!(c.h <= ze + 1e-12 && c.h > ze - 0.005, "x={x} h={}", c.h);
            assert_eq!(c.state, SoilState::Compacted);
        }
    }
    assert!(s.heap_mass() == 0.0 && s.current_pass().spilled_volume == 0.0);
    // long cut: 1.5 m × 0.1 m × 0.45 m = 0.0675 m³ in situ ≈ 118 kg > C·ρ_loose = 56 kg
    drag_line(&mut s, [2.2, ze], [1.0, ze]);
    let st = *s.current_pass();
    let rho_l = s.terrain().soil().loose.density;
    assert!((s.fill_volume() - 0.04).abs() < 1e-12);
    assert!((s.fill_soil_mass() - 0.04 * rho_l).abs() < 1e-9);
    assert!(st.spilled_volume > 0.0);
    assert!((st.removed_mass - (s.fill_soil_mass() + st.spilled_volume * rho_l)).abs() < 1e-6);
    // nothing leaves the section except what is in the bucket
    let m1 = s.terrain().mass_above(zr) * W;
    assert!(
        ((m0 - m1) - (s.fill_soil_mass() + s.heap_mass())).abs() < 1e-6 * m0,
        "terrain lost {} kg, bucket {} heap {}",
        m0 - m1,
        s.fill_soil_mass(),
        s.heap_mass()
    );
    // the overflow lies in the trench as loose soil (behind the bucket, and the heap)
    let loose = s.terrain().cells().iter().filter(|c| c.loose > 0.0).count();
    assert!(loose > 10);
    let heap = s.heap_mass();
    assert!(
        heap > 1.0,
        "a heap is pushed ahead of the full bucket: {heap}"
    );
    let stats = s.end_pass();
    assert_eq!(s.fill_mass(), 0.0);
    assert_eq!(s.heap_mass(), 0.0);
    // the bucket was full: the heap in front of the lip cannot be scooped, it slumps
    // back into the section and only the rated load leaves it
    assert!((stats.fill_soil_mass - 0.04 * rho_l).abs() < 1e-9);
    assert!((stats.rated_mass - 0.04 * rho_l).abs() < 1e-9);
    let m2 = s.terrain().mass_above(zr) * W;
    assert!(((m0 - m2) - stats.fill_soil_mass).abs() < 1e-9 * m0);
}

/// Terrain mass lost − (soil dumped + soil displaced by captured inclusions), kg, and
/// the pass statistics, for one drag along `path` and `end_pass`.
fn pass_balance(s: &mut SoilSim, path: &[[f64; 2]]) -> (f64, PassStats) {
    let zr = -3.0;
    let m0 = s.terrain().mass_above(zr) * W;
    for p in path.windows(2) {
        drag_line(s, p[0], p[1]);
    }
    let st = s.end_pass();
    let m1 = s.terrain().mass_above(zr) * W;
    ((m0 - m1) - (st.fill_soil_mass + st.displaced_mass), st)
}

#[test]
fn a_pass_removes_at_most_the_rated_load_and_the_rest_slumps_ahead() {
    // a partly filled bucket meets a long deep cut: it fills, pushes a heap, and the
    // pass ends with the edge still in the soil (no slump on the way out)
    let mut s = sim_with(soil_no_inclusions("clay-bricks-roots"));
    let ze = Z0 - 0.25;
    let path = [[2.6, Z0 + 0.01], [2.4, ze], [1.2, ze]];
    for p in path.windows(2) {
        drag_line(&mut s, p[0], p[1]);
    }
    let heap = s.heap_mass();
    assert!(heap > 20.0, "heap {heap}");
    let ahead = |s: &SoilSim| {
        let t = s.terrain();
        (0..t.len())
            .filter(|&i| t.x_of(i) < 1.2)
            .map(|i| t.column_mass(i, -3.0) * t.cell_size() * W)
            .sum::<f64>()
    };
    let a0 = ahead(&s);
    let zr = -3.0;
    let m_before_end = s.terrain().mass_above(zr) * W;
    let st = s.end_pass();
    let rated = s.rated_mass();
    assert!((rated - 0.04 * 1450.0).abs() < 1e-9);
    assert!(st.fill_mass <= rated + 1e-9, "{} > {rated}", st.fill_mass);
    // the heap did not leave with the bucket: it is back in the section, most of it
    // ahead of the edge (x < 1.2 m; the rest avalanched at the angle of repose into
    // the 0.25 m deep trench behind the lip). Measured: 66.0 % ahead (72.3 of 109.6 kg),
    // 66.0–66.1 % at half the cell size and half the drag step; bound 64–68 %. (It was
    // 94 % while the avalanche stopped after 400 sweeps, before it reached the trench.)
    let m_after_end = s.terrain().mass_above(zr) * W;
    assert!((m_after_end - m_before_end - heap).abs() < 1e-9 * m_after_end);
    let gained = ahead(&s) - a0;
    assert!(
        (0.64 * heap..=0.68 * heap).contains(&gained),
        "{gained} vs {heap}"
    );
}

#[test]
fn a_partly_full_bucket_scoops_the_heap_up_to_its_rated_load() {
    let mut s = sim_with(soil_no_inclusions("sandy-clay-loam"));
    let ze = Z0 - 0.1;
    drag_line(&mut s, [2.6, ze], [2.4, ze]);
    let soil = s.fill_soil_mass();
    // a heap as if left by an earlier overflow would be scooped by the final curl up to
    // the room left: here the bucket is far from full, so all of the fill leaves
    let st = s.end_pass();
    assert!((st.fill_soil_mass - soil).abs() < 1e-12);
    assert!(st.fill_mass < st.rated_mass);
}

#[test]
fn mass_is_conserved_to_round_off_with_rocks_and_roots() {
    for (name, rate) in [("sandy-clay-loam", 40.0), ("clay-bricks-roots", 60.0)] {
        let mut soil = load_preset(name).unwrap();
        soil.inclusions.rate = rate;
        let mut s =
            SoilSim::new(soil, &TerrainConfig::default(), BucketParams::default(), 5).unwrap();
        let m_ref = s.terrain().mass_above(-3.0) * W;
        let (mut rocks, mut roots) = (0, 0);
        for pass in 0..4 {
            let ze = Z0 - 0.12 * (pass + 1) as f64;
            let path = [[2.7, Z0 + 0.05], [2.4, ze], [1.3, ze], [1.1, Z0 + 0.1]];
            let (residual, st) = pass_balance(&mut s, &path);
            assert!(
                residual.abs() < 1e-10 * m_ref,
                "{name} pass {pass}: residual {residual} kg"
            );
            assert!(st.fill_mass <= st.rated_mass + 1e-9, "{st:?}");
            rocks += st.rocks_captured;
            roots += st.roots_snapped;
        }
        assert!(
            rocks > 3 && roots > 0,
            "{name}: {rocks} rocks, {roots} roots"
        );
    }
}

/// Across trench sections: the trench digs one terrain from bases stepping back 0.5 m
/// per cut (`iterdig_experiments::trench`), each cut overlapping the previous one's
/// slumped and loosened soil. Every pass of every section balances to round-off:
/// terrain mass lost = soil dumped + soil displaced by captured inclusions. Measured
/// worst residual 2.0e-14 of the 7806 kg section (44 rocks captured, 26 roots snapped
/// on the way); bound 1e-10 as in the single-section test.
#[test]
fn mass_is_conserved_across_trench_sections_with_rocks_and_roots() {
    let mut soil = load_preset("clay-bricks-roots").unwrap();
    soil.inclusions.rate = 40.0;
    let terrain = TerrainConfig {
        x_min: -1.0,
        ..TerrainConfig::default()
    };
    let mut s = SoilSim::new(soil, &terrain, BucketParams::default(), 11).unwrap();
    let m_ref = s.terrain().mass_above(-3.0) * W;
    let (mut worst, mut rocks, mut roots) = (0.0f64, 0, 0);
    for section in 0..4 {
        let dx = -0.5 * section as f64;
        for pass in 0..3 {
            let ze = Z0 - 0.15 * (pass + 1) as f64;
            let path =
                [[2.7, Z0 + 0.05], [2.4, ze], [1.3, ze], [1.1, Z0 + 0.1]].map(|[x, z]| [x + dx, z]);
            let (residual, st) = pass_balance(&mut s, &path);
            worst = worst.max(residual.abs() / m_ref);
            assert!(
                residual.abs() < 1e-10 * m_ref,
                "section {section} pass {pass}: residual {residual} kg"
            );
            rocks += st.rocks_captured;
            roots += st.roots_snapped;
        }
    }
    println!("worst residual {worst:.2e} of {m_ref:.0} kg; {rocks} rocks, {roots} roots");
    assert!(rocks > 3 && roots > 0, "{rocks} rocks, {roots} roots");
}

#[test]
fn overlapping_inclusions_are_counted_once() {
    use iterdig_soil::inclusions::sphere_parts;
    let r = 0.05;
    let rock = |x: f64| Inclusion {
        kind: InclusionType::Rock,
        x,
        z: -1.0,
        radius: r,
        strength: 1.0,
        mass: 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
        status: InclusionStatus::Captured,
    };
    let v = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let above = |_: f64| 0.0;
    // alone: the sphere, all of it between the surface (z = 0) and a line below it
    let (t, between, below) = sphere_parts(&rock(1.0), &[], above, -2.0);
    assert!((t - v).abs() < 1e-15 && (between - v).abs() < 1e-15 && below == 0.0);
    // split at its centre: half below (midpoint rule, symmetric grid)
    let (_, between, below) = sphere_parts(&rock(1.0), &[], above, -1.0);
    assert!((between - 0.5 * v).abs() < 1e-3 * v && (below - 0.5 * v).abs() < 1e-3 * v);
    // a coincident sphere adds nothing; a disjoint one all of its volume
    assert_eq!(sphere_parts(&rock(1.0), &[rock(1.0)], above, -2.0).0, 0.0);
    assert!((sphere_parts(&rock(1.0), &[rock(1.2)], above, -2.0).0 - v).abs() < 1e-15);
    // two equal spheres at distance d = r overlap by the lens π(4r + d)(2r − d)²/12
    let lens = std::f64::consts::PI * (4.0 * r + r) * (2.0 * r - r).powi(2) / 12.0;
    let (t, _, _) = sphere_parts(&rock(1.0 + r), &[rock(1.0)], above, -2.0);
    assert!((t - (v - lens)).abs() < 0.02 * v, "{t} vs {}", v - lens);

    // a soil packed with overlapping rocks: what a pass removes is never denser than
    // the densest material in it
    let mut soil = load_preset("sandy-clay-loam").unwrap();
    soil.inclusions.rate = 1000.0;
    let rho_max = [
        soil.undisturbed.density + soil.compaction.density_gain,
        soil.inclusions.rock.density,
        soil.inclusions.brick.density,
    ]
    .into_iter()
    .fold(0.0, f64::max);
    let mut s = SoilSim::new(soil, &TerrainConfig::default(), BucketParams::default(), 9).unwrap();
    for pass in 0..3 {
        let ze = Z0 - 0.1 * (pass + 1) as f64;
        let path = [[2.7, Z0 + 0.05], [2.4, ze], [1.6, ze], [1.4, Z0 + 0.1]];
        let (residual, st) = pass_balance(&mut s, &path);
        assert!(st.rocks_captured > 5, "{st:?}");
        let rho = st.removed_mass / st.removed_volume;
        assert!(
            rho <= rho_max,
            "pass {pass}: {rho} kg/m³ > {rho_max}: {st:?}"
        );
        // what the bucket dumps was cut in this pass
        assert!(st.fill_mass <= st.removed_mass + 1e-9, "{st:?}");
        assert!(st.fill_mass <= st.rated_mass + 1e-9, "{st:?}");
        assert!(residual.abs() < 1e-6, "pass {pass}: residual {residual} kg");
    }
}

#[test]
fn compacted_floor_gives_more_force_than_fresh_soil() {
    let mut soil = soil_no_inclusions("sandy-clay-loam");
    let mut a = sim_with(soil.clone());
    soil.compaction.rate = 0.0; // same geometry, no compaction
    let mut b = sim_with(soil);
    for s in [&mut a, &mut b] {
        drag_line(s, [2.0, Z0 - 0.1], [1.9, Z0 - 0.1]);
        s.end_pass();
    }
    let t = tool(1.95, Z0 - 0.13, -0.3, 0.0);
    // the edge pushes into the face long enough to mobilise the full resistance
    a.relax(&t, 1.0);
    b.relax(&t, 1.0);
    let (fa, fb) = (a.force(&t), b.force(&t));
    assert!(fa.fx > 1.1 * fb.fx, "compacted {} fresh {}", fa.fx, fb.fx);
    // a second pass compacts more: κ = 1 − (1 − rate)²
    let rate = a.terrain().soil().compaction.rate;
    drag_line(&mut a, [2.0, Z0 - 0.1], [1.9, Z0 - 0.1]);
    let k = a.terrain().cells()[a.terrain().index_of(1.95)].kappa;
    // (the settled layer is re-compacted together with a sliver of undisturbed soil)
    assert!(
        k > rate && (k - (1.0 - (1.0 - rate).powi(2))).abs() < 0.02,
        "κ {k}"
    );
}

#[test]
fn heel_resists_descent_and_yields_plastically() {
    let mut s = sim_with(soil_no_inclusions("sandy-clay-loam"));
    drag_line(&mut s, [2.2, Z0 - 0.1], [1.8, Z0 - 0.1]);
    // on the horizontal cut floor the heel is clear: only FEE + fill weight (downward)
    let f = s.force(&tool(1.8, Z0 - 0.1, -0.3, 0.0));
    assert_eq!(f.bearing, f.bearing.min(1.0));
    // edge 2 cm below the floor behind it: heel pen = 0.02 − 0.08·tan 8° = 8.8 mm
    let f = s.force(&tool(1.8, Z0 - 0.12, -0.3, -0.05));
    assert!(f.bearing > 300.0, "{f:?}");
    // elastic part k·pen plus the floor damping c·(−vz) of the descent
    assert!(f.bearing <= 1.0e5 * 0.0088 + 1.0e4 * 0.05 + 1.0, "{f:?}");
    // driving the edge much deeper makes the floor yield: force saturates, floor sinks
    let deep = s.force(&tool(1.8, Z0 - 0.3, -0.3, -0.05));
    // elastic would be 1e5 N/m × 0.189 m = 18.9 kN; the plastic limit is ~1–3 kN
    assert!(deep.bearing < 4000.0 && deep.bearing > 500.0, "{deep:?}");
    let h0 = s.terrain().height(1.88);
    let m0 = s.terrain().mass_above(-2.0);
    let b0 = s.fill_soil_mass();
    s.advance(&tool(1.8, Z0 - 0.3, -0.3, -0.05), 0.01);
    assert!(
        s.terrain().height(1.88) < h0 - 0.05,
        "{} {}",
        h0,
        s.terrain().height(1.88)
    );
    assert!(s.current_pass().sunk_volume > 0.0);
    // mass conserved: densification + lateral heave; only the cut chip left (bucket)
    let m1 = s.terrain().mass_above(-2.0);
    let into = (s.fill_soil_mass() - b0) / W;
    assert!((m0 - m1 - into).abs() < 1e-9 * m0, "{m0} {m1} {into}");
}

#[test]
fn stiffness_bounded_along_a_pass() {
    let mut s = clay_with_inclusions(20.0, 11);
    // entry, descent, horizontal drag, exit
    drag_line(&mut s, [2.4, Z0 + 0.02], [2.2, Z0 - 0.15]);
    drag_line(&mut s, [2.2, Z0 - 0.15], [1.6, Z0 - 0.2]);
    let h = 1e-5;
    let mut kmax: f64 = 0.0;
    for k in 0..2000 {
        let x = 2.5 - k as f64 * 0.0005;
        // Reachable states only: the edge at or behind the face it cut (x ≥ 1.6 + look-
        // ahead + a cell); ahead of the face the edge would be inside uncut soil, and
        // just behind it the depth read crosses the face (documented exception).
        if x < 1.62 {
            continue;
        }
        for z in [Z0 - 0.05, Z0 - 0.15, Z0 - 0.19, Z0 - 0.22] {
            let f0 = s.force(&tool(x, z, -0.3, -0.02));
            let fx = s.force(&tool(x + h, z, -0.3, -0.02));
            let fz = s.force(&tool(x, z + h, -0.3, -0.02));
            for (j, d) in [fx.fx - f0.fx, fx.fz - f0.fz, fz.fx - f0.fx, fz.fz - f0.fz]
                .iter()
                .enumerate()
            {
                if d.abs() / h > kmax {
                    kmax = d.abs() / h;
                    println!("k={kmax:.3e} at x={x} z={z} comp={j}");
                }
            }
        }
    }
    assert!(kmax <= 2.0e5, "max stiffness {kmax:.3e} N/m");
}

#[test]
fn rock_resists_then_is_captured() {
    let mut s = with_inclusion("sandy-clay-loam", InclusionType::Rock, 0.05, 2000.0, 3.0);
    let ze = Z0 - 0.1;
    drag_line(&mut s, [1.8, ze], [1.56, ze]);
    let before = s.force(&tool(1.56, ze, -0.3, 0.0));
    assert!(before.inclusion_fx.abs() < 1e-9);
    let at = s.force(&tool(1.5, ze, -0.3, 0.0));
    assert!((at.inclusion_fx - 2000.0).abs() < 1e-9); // peak = strength at the centre
    let half = s.force(&tool(1.525, ze, -0.3, 0.0));
    assert!((half.inclusion_fx - 2000.0 * 0.5625).abs() < 1e-9); // (1 − 0.5²)²
    let m0 = s.fill_mass();
    drag_line(&mut s, [1.56, ze], [1.49, ze]);
    assert_eq!(s.inclusions()[0].status, InclusionStatus::Captured);
    assert!(s.fill_mass() > m0 + 3.0 - 1e-12);
    assert_eq!(s.current_pass().rocks_captured, 1);
    assert_eq!(s.force(&tool(1.5, ze, -0.3, 0.0)).inclusion_fx, 0.0);
}

#[test]
fn root_stretches_then_snaps() {
    let mut s = with_inclusion("clay-bricks-roots", InclusionType::Root, 0.005, 1000.0, 0.0);
    let ze = Z0 - 0.1;
    drag_line(&mut s, [1.6, ze], [1.5, ze]);
    let InclusionStatus::Hooked(x0) = s.inclusions()[0].status else {
        panic!("{:?}", s.inclusions()[0].status)
    };
    let f = s.force(&tool(x0 - 0.01, ze, -0.3, 0.0));
    assert!((f.inclusion_fx - ROOT_STIFFNESS * 0.01).abs() < 1e-6);
    // snaps once k·stretch ≥ strength (stretch 2 cm for 1 kN)
    drag_line(&mut s, [1.5, ze], [x0 - 0.025, ze]);
    assert_eq!(s.inclusions()[0].status, InclusionStatus::Snapped);
    assert_eq!(s.current_pass().roots_snapped, 1);
}

#[test]
fn inclusions_are_deterministic_and_denser_with_depth() {
    let mut field = load_preset("sandy-clay-loam").unwrap().inclusions;
    let a = generate(&field, 0.5, 3.0, Z0, 42);
    let b = generate(&field, 0.5, 3.0, Z0, 42);
    let c = generate(&field, 0.5, 3.0, Z0, 43);
    assert_eq!(a, b);
    assert_ne!(a, c);
    // λ(depth) = λ0(1 + k·depth), k = 4/m, D = 1.2 m: expected counts in [0, 0.6] and
    // [0.6, 1.2] are ∝ 0.6 + 2·0.36 = 1.32 and 0.6 + 2·(1.44 − 0.36) = 2.76: ratio 2.09
    field.rate = 200.0;
    let v = generate(&field, 0.5, 3.0, Z0, 5);
    let upper = v.iter().filter(|i| Z0 - i.z < 0.6).count() as f64;
    let lower = v.len() as f64 - upper;
    // expected total 200·2.5·4.08 = 2040
    assert!(
        (v.len() as f64 - 2040.0).abs() < 4.0 * 2040f64.sqrt(),
        "{}",
        v.len()
    );
    assert!(
        (lower / upper - 2.09).abs() < 0.25,
        "ratio {}",
        lower / upper
    );
    // whole simulations are bit-identical for a seed
    let run = |seed| {
        let mut s = SoilSim::new(
            load_preset("sandy-clay-loam").unwrap(),
            &TerrainConfig::default(),
            BucketParams::default(),
            seed,
        )
        .unwrap();
        let mut out = Vec::new();
        for k in 0..400 {
            let t = tool(2.5 - 0.003 * k as f64, Z0 - 0.0005 * k as f64, -0.3, -0.05);
            out.push(s.force(&t).fx.to_bits());
            s.advance(&t, 0.01);
        }
        out
    };
    assert_eq!(run(9), run(9));
}

fn cut_sim() -> SoilSim {
    let mut soil = load_preset("sandy-clay-loam").unwrap();
    soil.inclusions.rate = 20.0;
    let mut s = SoilSim::new(soil, &TerrainConfig::default(), BucketParams::default(), 3).unwrap();
    drag_line(&mut s, [2.4, Z0 + 0.02], [2.0, Z0 - 0.2]);
    drag_line(&mut s, [2.0, Z0 - 0.2], [1.5, Z0 - 0.2]);
    // `drag_line` does not mobilise: without this the cut resistance and the heel's
    // friction were 0 and the property never saw the FEE term.
    s.relax(&tool(1.5, Z0 - 0.2, -0.3, 0.0), 1.0);
    s
}

/// Where the edge reads the terrain: the cut at x − lookahead, the heel at
/// x + L_h·cos(clearance) with the clearance of `contact.rs` (rake − bottom angle,
/// clamped to [heel clearance, 80°]).
fn read_points(b: &BucketParams, x: f64, rake: f64) -> (f64, f64) {
    let clearance = (rake - b.bottom_angle).clamp(b.heel_clearance, 80f64.to_radians());
    (x - b.lookahead, x + b.heel_length * clearance.cos())
}

/// Tip x: uniform over the cut half the time, else within 1e-6 m of a point where the
/// cut or the heel reads the terrain at a node of its linear interpolation (a kink) or
/// half-way between two (where a nearest-node read would jump).
fn tip_x() -> impl Strategy<Value = (f64, bool, usize)> {
    prop_oneof![
        (1.3f64..2.6).prop_map(|x| (x, false, 0)),
        (any::<bool>(), 320usize..840).prop_map(|(heel, i)| (0.0, heel, i)),
    ]
}

/// The inclusion search window of `force` (the code's `reach`): the largest radius
/// plus the longest root stretch before snapping plus 1 cm.
fn inclusion_reach(s: &SoilSim) -> f64 {
    let inc = s.inclusions();
    let r_max = inc.iter().map(|i| i.radius).fold(0.0, f64::max);
    let stretch = inc
        .iter()
        .filter(|i| i.kind == InclusionType::Root)
        .map(|i| i.strength / ROOT_STIFFNESS)
        .fold(0.0, f64::max);
    r_max + stretch + 0.01
}

/// A rock the edge has passed the centre of since the last `advance` keeps its full
/// resistance wherever the edge is until that `advance` captures it: no step at the end
/// of the search window (before the fix, 2 000 N → 0 N across 2e-7 m at
/// x = rock.x − reach, found by `force_is_continuous`).
#[test]
fn a_rock_being_pushed_out_keeps_its_resistance_until_captured() {
    let mut s = with_inclusion("sandy-clay-loam", InclusionType::Rock, 0.05, 2000.0, 3.0);
    let ze = Z0 - 0.1;
    drag_line(&mut s, [1.8, ze], [1.52, ze]); // the near side, in the band
    let reach = inclusion_reach(&s);
    let at = |x: f64| s.force(&tool(x, ze, -0.3, 0.0)).inclusion_fx;
    for x in [1.5, 1.45, 1.5 - reach + 1e-7, 1.5 - reach - 1e-7, 0.9] {
        assert_eq!(at(x), 2000.0, "x = {x}");
    }
    drag_line(&mut s, [1.52, ze], [1.495, ze]);
    assert_eq!(s.inclusions()[0].status, InclusionStatus::Captured);
}

/// An edge that passed above a rock (its band's top at z_i + r) and dips into the band
/// behind it (≥ 1 radius past the centre) does not touch it: the rock stays in the
/// ground and resists nothing. Before the fix it was captured from up to 5.5 radii
/// behind: 32 of 131 captures over the 4 paper cuts and 80 sites (20 per shipped soil,
/// `ct`, 8 passes; docs/soil.md §4).
#[test]
fn an_edge_that_dips_into_the_band_behind_a_rock_leaves_it() {
    let mut s = with_inclusion("sandy-clay-loam", InclusionType::Rock, 0.05, 2000.0, 3.0);
    let (zi, r) = (Z0 - 0.1, 0.05);
    let above = zi + 1.1 * r;
    drag_line(&mut s, [1.8, above], [1.4, above]);
    assert_eq!(s.inclusions()[0].status, InclusionStatus::Intact);
    let dip = zi + 0.9 * r;
    drag_line(&mut s, [1.4, above], [1.38, dip]);
    assert_eq!(s.inclusions()[0].status, InclusionStatus::Intact);
    assert_eq!(s.current_pass().rocks_captured, 0);
    assert_eq!(s.force(&tool(1.38, dip, -0.3, 0.0)).inclusion_fx, 0.0);
    // within a radius behind the centre the edge meets the rock's rear half:
    // S·b((x − x_i)/r)·b((z − z_i)/r), b(u) = (1 − u²)²
    let f = s.force(&tool(1.5 - 0.5 * r, dip, -0.3, 0.0)).inclusion_fx;
    let b = |u: f64| (1.0 - u * u).powi(2);
    assert!((f - 2000.0 * b(0.5) * b(0.9)).abs() < 1e-9, "{f}");
}

/// Likewise a root: an edge that dips into its band beyond its span does not hook it,
/// and one below it that has not passed under it does not cut it.
#[test]
fn an_edge_beyond_a_root_neither_hooks_nor_cuts_it() {
    let root = || with_inclusion("clay-bricks-roots", InclusionType::Root, 0.005, 1000.0, 0.0);
    let (zi, r) = (Z0 - 0.1, 0.005);
    // above it, then down into its band 1.3 cm beyond it
    let mut s = root();
    drag_line(&mut s, [1.7, zi + 2.0 * r], [1.45, zi + 2.0 * r]);
    drag_line(&mut s, [1.45, zi + 2.0 * r], [1.487, zi]);
    assert_eq!(s.inclusions()[0].status, InclusionStatus::Intact);
    assert_eq!(s.force(&tool(1.487, zi, -0.3, 0.0)).inclusion_fx, 0.0);
    // above it, then straight down past its band: not cut in the chip
    let mut s = root();
    drag_line(&mut s, [1.7, zi + 2.0 * r], [1.48, zi + 2.0 * r]);
    drag_line(&mut s, [1.48, zi + 2.0 * r], [1.48, zi - 2.0 * r]);
    assert_eq!(s.inclusions()[0].status, InclusionStatus::Intact);
    assert_eq!(s.current_pass().roots_snapped, 0);
    // the near side, in its band: hooked, as before
    let mut s = root();
    drag_line(&mut s, [1.7, zi], [1.503, zi]);
    assert!(matches!(
        s.inclusions()[0].status,
        InclusionStatus::Hooked(_)
    ));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, rng_seed: proptest::test_runner::RngSeed::Fixed(14), ..ProptestConfig::default() })]
    /// The force is Lipschitz in the edge's depth below the terrain it reads. The heel
    /// reads the terrain across the vertical end face of the cut at x = 1.5 m, where
    /// the 5 mm linear interpolation makes the floor 0.2 m higher within one cell
    /// (slope 40): there the force moves by up to 1.2e7 N per metre of x (measured
    /// over 2·10⁵ random cases), not because it jumps but because the floor under the
    /// heel does. So the bound is on the change of the penetrations as read from the
    /// terrain (Δpen_heel, Δd_cut), with the model's own constants: the floor's elastic
    /// stiffness k_f plus its damping fading in over contact_eps (c_f·|v_z|/ε, up to
    /// 2e6 N/m at 0.2 m/s), the cut's depth stiffness (≤ 2e5 N/m), the strength's change
    /// along x (≤ 2e5 N/m, across compacted cells) and the velocity sensitivity
    /// F/v_reg ≲ 2e6 N·s/m. Over 2·10⁵ cases of this sampling (half with the cut
    /// resistance mobilised) the largest ratio of change to bound was 0.51 (2026-12-22;
    /// 0.47 before the inclusion fix, which had to skip the 4 % of cases near a rock the
    /// edge was past, where the force stepped at the search window's end); with the strength read nearest-node instead of interpolated, the ratio
    /// reaches 1300 and this test fails on its first kinked case.
    #[test]
    fn force_is_continuous(
        (xu, heel, node) in tip_x(), z in -0.85f64..-0.5, vx in -0.5f64..0.5, vz in -0.2f64..0.2,
        rake in 0.5f64..1.8, dx in -1e-6f64..1e-6, dz in -1e-6f64..1e-6,
        dvx in -1e-6f64..1e-6, dvz in -1e-6f64..1e-6,
    ) {
        thread_local!(static S: SoilSim = cut_sim());
        S.with(|s| {
            let b = BucketParams::default();
            let t = s.terrain();
            let x = if xu > 0.0 {
                xu
            } else {
                let (xa, xh) = read_points(&b, 0.0, rake);
                t.x_of(0) + 0.5 * t.cell_size() * node as f64 - if heel { xh } else { xa }
            };
            let a = s.force(&ToolState { tip: [x, z], tip_vel: [vx, vz], rake });
            let f = s.force(&ToolState { tip: [x + dx, z + dz], tip_vel: [vx + dvx, vz + dvz], rake });
            let (xa, xh) = read_points(&b, x, rake);
            let d_pen = (t.height(xh + dx) - t.height(xh)).abs() + dz.abs();
            let d_cut = (t.height(xa + dx) - t.height(xa)).abs() + dz.abs();
            let k_heel = b.floor_stiffness + b.floor_damping * (vz.abs() + 1e-6) / b.contact_eps;
            let bound = k_heel * d_pen + 2.0e5 * d_cut + 2.0e5 * dx.abs()
                + 2.0e6 * (dvx.abs() + dvz.abs()) + 1e-6;
            prop_assert!((a.fx - f.fx).abs() <= bound, "fx {} -> {} (bound {bound})", a.fx, f.fx);
            prop_assert!((a.fz - f.fz).abs() <= bound, "fz {} -> {} (bound {bound})", a.fz, f.fz);
            Ok(())
        })?;
    }
}

#[test]
fn a_snapshot_taken_mid_pass_replays_to_the_same_bits() {
    let mut s = clay_with_inclusions(60.0, 4);
    drag_line(&mut s, [2.7, Z0 + 0.05], [2.4, Z0 - 0.3]);
    s.end_pass();
    // the second pass, stopped half-way through its drag: terrain, inclusions, bucket
    // load, heap and the contact's mobilisation are all in the snapshot
    drag_line(&mut s, [2.7, Z0 + 0.05], [2.3, Z0 - 0.35]);
    let snap = s.snapshot();
    let run = |s: &mut SoilSim| {
        let mut bits = Vec::new();
        for k in 0..500 {
            let t = tool(2.3 - 0.002 * k as f64, Z0 - 0.35, -0.3, 0.0);
            s.relax(&t, 0.0033);
            let f = s.force(&t);
            bits.extend([f.fx.to_bits(), f.fz.to_bits(), f.fill_mass.to_bits()]);
            s.advance(&t, 0.01);
        }
        let st = s.end_pass();
        bits.extend([st.fill_mass.to_bits(), st.removed_mass.to_bits()]);
        bits
    };
    let first = run(&mut s);
    let after_first = s.snapshot();
    assert!(s.history().len() == 2 && first.len() > 1000);
    s.restore(snap.clone());
    assert_eq!(s.state(), &snap);
    let second = run(&mut s);
    assert_eq!(first, second, "the replay differs");
    assert_eq!(s.state(), &after_first, "the replayed state differs");
    // the snapshot is a value: the run did not change it, and a different state differs
    assert_ne!(&snap, &after_first);
}

#[test]
fn bad_bucket_and_terrain_values_are_rejected_naming_key_value_and_range() {
    let soil = || load_preset("sandy-clay-loam").unwrap();
    let bucket = |f: fn(&mut BucketParams)| {
        let mut b = BucketParams::default();
        f(&mut b);
        b
    };
    let cases: [(BucketParams, TerrainConfig, &str, &str); 5] = [
        // formerly clamped silently to 1.2e5
        (
            bucket(|b| b.floor_stiffness = 2.0e5),
            TerrainConfig::default(),
            "`bucket.floor_stiffness` = 200000",
            "0 ≤ floor_stiffness ≤ 120000 N/m",
        ),
        // formerly raised silently to 1e-5
        (
            bucket(|b| b.contact_eps = 0.0),
            TerrainConfig::default(),
            "`bucket.contact_eps` = 0",
            "0.00001 ≤ contact_eps",
        ),
        // formerly raised silently to two cells
        (
            bucket(|b| b.lookahead = 0.004),
            TerrainConfig::default(),
            "`bucket.lookahead` = 0.004",
            "(≥ 2 terrain cells)",
        ),
        (
            bucket(|b| b.width = f64::NAN),
            TerrainConfig::default(),
            "`bucket.width` = NaN",
            "0 < width ≤ 5 m",
        ),
        // formerly clamped silently to 1 cm
        (
            BucketParams::default(),
            TerrainConfig {
                cell: 0.02,
                ..TerrainConfig::default()
            },
            "`terrain.cell` = 0.02",
            "1e-4 ≤ cell ≤ 0.01 m",
        ),
    ];
    for (b, t, what, range) in cases {
        let e = SoilSim::new(soil(), &t, b, 1).unwrap_err().to_string();
        assert!(e.contains(what) && e.contains(range), "{e}");
    }
    assert!(SoilSim::new(
        soil(),
        &TerrainConfig::default(),
        BucketParams::default(),
        1
    )
    .is_ok());
}

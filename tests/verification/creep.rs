//! Creep verification (validation.md C1–C5) of the `creep` stage, run in memory.
//!
//! References are computed here: the Blackburn closed form ε(σ, t) of the law at constant
//! stress (C1) and an adaptive Dormand–Prince solve of the uniaxial relaxation ODE
//! σ = E(ε0 − ε_c) with the same law and hardening rule (C2, C4). The law itself is checked
//! against the published 304H numbers in `tests/unit/creep_laws.rs`.

use mpscreep::Error;
use mpscreep_core::march::MemoryObserver;
use mpscreep_core::material::creep::Hardening;
use mpscreep_core::material::creep::{try_build, CreepLaw};

use crate::common;

/// The paper's plate (0.05 × 0.10 m) with symmetry supports (left, top) or a clamped top.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plate(
    spacing: f64,
    supports: &str,
    temperature: f64,
    e: f64,
    traction: f64,
    schedule: &str,
    time: &str,
    hardening: &str,
) -> String {
    let supports = match supports {
        "symmetric" => "  - {name: left, edge: left, symmetry: true}\n  - {name: top, edge: top, symmetry: true}",
        _ => "  - {name: top, edge: top, clamp: true}",
    };
    format!(
        r#"
version: 1
geometry: {{rectangle: {{min: [0, 0], max: [0.05, 0.10]}}}}
particles: {{spacing: {spacing}}}
material:
  E: {e}
  nu: 0.3
  temperature: {temperature}
  creep: {{law: ornl-304h, hardening: {hardening}}}
boundary:
{supports}
  - {{name: bottom, edge: bottom, traction: [0.0, {t}]}}
loading:
{schedule}
time: {time}
output:
  times: [1, 10, 100, 1000]
"#,
        t = -traction
    )
}

pub(crate) const CREEP: &str = "  - load: {factor: 1.0}\n  - hold: {duration: 1000.0}";
pub(crate) const RELAX: &str = "  - load: {factor: 1.0}\n  - hold: {duration: 1000.0, control: displacement}";

/// Runs the march of a scene in memory.
pub(crate) fn run(yaml: &str) -> Result<(MemoryObserver, mpscreep_core::march::CreepSummary), Error> {
    let m = common::model(yaml);
    let march = mpscreep::stages::creep::march(&m.scene, &m.particles, &m.table, faer::Par::Seq, None)?;
    let mut obs = MemoryObserver::default();
    let st = march.initial_state()?;
    let summary = march.run(st, &mut obs)?;
    Ok((obs, summary))
}

pub(crate) fn law(temperature: f64, hardening: Hardening) -> std::sync::Arc<dyn CreepLaw> {
    let yaml = plate(0.01, "symmetric", temperature, 1.0e5, 50.0, CREEP, "{}", "units");
    let s = common::scene(&yaml);
    let mut spec = s.material.creep.expect("creep section");
    spec.hardening = hardening;
    try_build(&spec, temperature).expect("law")
}

/// Adaptive Dormand–Prince 5(4) for y' = f(t, y), returning y at the requested times.
fn dopri(f: &dyn Fn(f64, &[f64]) -> Vec<f64>, y0: &[f64], times: &[f64], rtol: f64, atol: f64) -> Vec<Vec<f64>> {
    const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
    ];
    const B5: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
    const B4: [f64; 7] = [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0];
    let n = y0.len();
    let mut y = y0.to_vec();
    let mut t = 0.0;
    let mut h: f64 = 1e-6;
    let mut out = Vec::new();
    for &target in times {
        while t < target {
            let h_try = h.min(target - t);
            let mut k: Vec<Vec<f64>> = Vec::with_capacity(7);
            for s in 0..7 {
                let ys: Vec<f64> = (0..n).map(|i| y[i] + h_try * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>()).collect();
                k.push(f(t + C[s] * h_try, &ys));
            }
            let y5: Vec<f64> = (0..n).map(|i| y[i] + h_try * (0..7).map(|s| B5[s] * k[s][i]).sum::<f64>()).collect();
            let y4: Vec<f64> = (0..n).map(|i| y[i] + h_try * (0..7).map(|s| B4[s] * k[s][i]).sum::<f64>()).collect();
            let err = (0..n).map(|i| ((y5[i] - y4[i]) / (atol + rtol * y5[i].abs().max(y[i].abs()))).powi(2)).sum::<f64>() / n as f64;
            let err = err.sqrt();
            if err <= 1.0 {
                t += h_try;
                y = y5;
            }
            h = h_try * (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
        }
        out.push(y.clone());
    }
    out
}

/// The uniaxial relaxation reference: σ(t) from σ0 with the law and hardening rule.
pub(crate) fn relaxation_reference(law: &dyn CreepLaw, hardening: Hardening, e: f64, s0: f64, times: &[f64]) -> Vec<f64> {
    let eps0 = s0 / e;
    match hardening {
        Hardening::Units => {
            // y = [ε1, ε2, ε3]
            let f = |_t: f64, y: &[f64]| -> Vec<f64> {
                let s = e * (eps0 - y[0] - y[1] - y[2]);
                let p = law.units(s.max(0.0)).expect("units");
                vec![p.r1 * (p.c1 - y[0]), p.r2 * (p.c2 - y[1]), p.edot_m]
            };
            dopri(&f, &[0.0; 3], times, 1e-10, 1e-16).iter().map(|y| e * (eps0 - y[0] - y[1] - y[2])).collect()
        }
        Hardening::Time => {
            let f = |t: f64, y: &[f64]| -> Vec<f64> {
                let s = e * (eps0 - y[0]);
                let r = law.rate_terms(s.max(0.0), t);
                vec![r[0] + r[1] + r[2]]
            };
            dopri(&f, &[0.0], times, 1e-10, 1e-16).iter().map(|y| e * (eps0 - y[0])).collect()
        }
        Hardening::Strain => {
            let f = |_t: f64, y: &[f64]| -> Vec<f64> {
                let s = e * (eps0 - y[0]);
                let ts = law.time_at_strain(s.max(0.0), y[0]);
                let r = law.rate_terms(s.max(0.0), ts);
                vec![r[0] + r[1] + r[2]]
            };
            dopri(&f, &[0.0], times, 1e-10, 1e-16).iter().map(|y| e * (eps0 - y[0])).collect()
        }
    }
}

/// C1: the plate with symmetry supports creeps at uniform stress; the mean axial creep
/// strain follows the Blackburn closed form within 0.5 % at 1, 10, 100 and 1000 h.
#[test]
fn c1_symmetric_plate_follows_the_blackburn_closed_form() {
    let s = 88.263;
    let yaml = plate(0.005, "symmetric", 650.0, 144199.0, s, CREEP, "{}", "units");
    let (obs, summary) = run(&yaml).expect("march");
    let law = law(650.0, Hardening::Units);
    for t in [1.0, 10.0, 100.0, 1000.0] {
        let got = obs.at("strain_creep_axial_mean", t).expect("output time hit exactly");
        let want = law.strain(s, t);
        let rel = (got / want - 1.0).abs();
        println!("C1 t = {t:6} h: creep strain {got:.6e}, closed form {want:.6e}, relative error {rel:.2e}");
        assert!(rel < 5e-3, "t = {t}: {got} vs {want}");
        let stress = obs.at("stress_axial_mean", t).expect("stress");
        assert!((stress - s).abs() < 1e-6 * s, "the stress stays uniform: {stress}");
    }
    assert!(summary.accepted > 10);
}

/// C2: relaxation from 104 MPa at 600 °C with the loaded edge held: the stress follows the
/// ODE reference of the unit model within 0.5 %; total strain constant, elastic strain falls,
/// creep strain rises.
#[test]
fn c2_relaxation_follows_the_ode_reference() {
    let (e, s0) = (148919.0, 104.0);
    let yaml = plate(0.005, "symmetric", 600.0, e, s0, RELAX, "{}", "units");
    let (obs, _) = run(&yaml).expect("march");
    let law = law(600.0, Hardening::Units);
    let times = [1.0, 10.0, 100.0, 1000.0];
    let reference = relaxation_reference(law.as_ref(), Hardening::Units, e, s0, &times);
    for (t, want) in times.iter().zip(&reference) {
        let got = obs.at("stress_axial_mean", *t).expect("output time hit exactly");
        let rel = (got / want - 1.0).abs();
        println!("C2 t = {t:6} h: stress {got:.4} MPa, ODE {want:.4} MPa, relative error {rel:.2e}");
        assert!(rel < 5e-3, "t = {t}: {got} vs {want}");
    }
    let (_, total) = obs.series("strain_total_axial_mean").expect("series");
    let (_, elastic) = obs.series("strain_elastic_axial_mean").expect("series");
    let (_, creep) = obs.series("strain_creep_axial_mean").expect("series");
    let t0 = total[0];
    for k in 1..total.len() {
        assert!((total[k] - t0).abs() <= 1e-10 * t0.abs(), "total strain constant: {} vs {t0}", total[k]);
        assert!(elastic[k].abs() <= elastic[k - 1].abs() * (1.0 + 1e-12), "elastic strain falls");
        assert!(creep[k].abs() >= creep[k - 1].abs() * (1.0 - 1e-12), "creep strain rises");
    }
}

/// C2 with time and strain hardening of the total curve: each against its own ODE.
#[test]
fn c2_relaxation_with_time_and_strain_hardening() {
    let (e, s0) = (148919.0, 104.0);
    let times = [1.0, 10.0, 100.0, 1000.0];
    for (name, h) in [("time", Hardening::Time), ("strain", Hardening::Strain)] {
        let yaml = plate(0.01, "symmetric", 600.0, e, s0, RELAX, "{}", name);
        let (obs, _) = run(&yaml).expect("march");
        let law = law(600.0, h);
        let reference = relaxation_reference(law.as_ref(), h, e, s0, &times);
        for (t, want) in times.iter().zip(&reference) {
            let got = obs.at("stress_axial_mean", *t).expect("output time");
            let rel = (got / want - 1.0).abs();
            println!("C2 {name} hardening t = {t:6} h: stress {got:.4} MPa, ODE {want:.4} MPa, relative error {rel:.2e}");
            assert!(rel < 5e-3, "{name} t = {t}: {got} vs {want}");
        }
    }
}

/// C1 with the clamped top as in the paper: reports the difference from the closed form. The
/// clamp restrains the lateral contraction of creep near the top, so the mean creep strain is
/// lower; the particles' clamp layer is a boundary layer a few spacings thick, so the mean
/// approaches the uniform value as the spacing falls.
#[test]
fn c1_clamped_plate_difference_is_reported() {
    let s = 88.263;
    let law = law(650.0, Hardening::Units);
    let mut ratios = Vec::new();
    for spacing in [0.005, 0.0025] {
        let yaml = plate(spacing, "clamped", 650.0, 144199.0, s, CREEP, "{}", "units");
        let (obs, _) = run(&yaml).expect("march");
        let mut last = 0.0;
        for t in [1.0, 10.0, 100.0, 1000.0] {
            let got = obs.at("strain_creep_axial_mean", t).expect("output");
            let want = law.strain(s, t);
            last = got / want;
            println!("C1 clamped, spacing {spacing} m, t = {t:6} h: mean creep strain {got:.6e}, closed form {want:.6e}, ratio {last:.4}");
            assert!(got < want && got > 0.75 * want, "t = {t}: {got} vs {want}");
        }
        ratios.push(last);
    }
    assert!(ratios[1] > ratios[0], "the clamp's effect on the mean shrinks with the spacing: {ratios:?}");
}

/// C3: a compatible (uniform) creep strain in a body that can expand freely gives no stress.
#[test]
fn c3_compatible_creep_strain_gives_no_stress() {
    for scheme in ["consistent", "variational"] {
        let yaml = format!(
            r#"
version: 1
geometry: {{rectangle: {{min: [0, 0], max: [0.02, 0.04]}}}}
particles: {{spacing: 0.002}}
kernel: {{scheme: {scheme}}}
material: {{E: 150000, nu: 0.3}}
boundary:
  - {{name: left, edge: left, symmetry: true}}
  - {{name: bottom, edge: bottom, symmetry: true}}
"#
        );
        let m = common::model(&yaml);
        let s = m.system(None);
        let ec = [1.0e-3, -4.0e-4, 0.0];
        let sc: Vec<[f64; 3]> = (0..m.particles.len()).map(|_| s.sys.elastic.creep_stress(ec)).collect();
        let sol = s.sys.solve_rhs(&s.sys.creep_rhs(&sc), 1.0, None).expect("solve");
        let units = mpscreep_core::fields::CreepStrains {
            eps_c1: vec![ec; m.particles.len()],
            eps_c2: vec![[0.0; 3]; m.particles.len()],
            eps_c3: vec![[0.0; 3]; m.particles.len()],
        };
        let f = s.sys.fields(sol.u, Some(&units));
        let scale = s.sys.elastic.c_eps(ec).iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let worst = (0..m.particles.len())
            .filter(|&p| m.particles.kind[p] == mpscreep_core::particles::Kind::Free)
            .map(|p| f.stress[p].iter().fold(0.0f64, |a, v| a.max(v.abs())))
            .fold(0.0, f64::max);
        println!("C3 {scheme}: max |stress| / |C:eps_c| = {:.2e}", worst / scale);
        assert!(worst <= 1e-10 * scale, "{scheme}: {worst} vs {scale}");
    }
}

/// C4: time-step convergence of each integrator in relaxation at fixed steps: the error at
/// 10 h falls like Δt (first order).
#[test]
fn c4_integrators_converge_at_first_order() {
    let (e, s0) = (148919.0, 104.0);
    let law = law(600.0, Hardening::Units);
    let t_end = 10.0;
    let want = relaxation_reference(law.as_ref(), Hardening::Units, e, s0, &[t_end])[0];
    let schedule = "  - load: {factor: 1.0}\n  - hold: {duration: 10.0, control: displacement}";
    for integrator in ["euler", "exponential", "implicit"] {
        let mut errors = Vec::new();
        for dt in [0.5, 0.25, 0.125] {
            let time = format!("{{integrator: {integrator}, fixed_step: true, first_step: {dt}, max_step: {dt}}}");
            let yaml =
                plate(0.01, "symmetric", 600.0, e, s0, schedule, &time, "units").replace("  times: [1, 10, 100, 1000]", "  times: [10]");
            let (obs, _) = run(&yaml).expect("march");
            let got = obs.at("stress_axial_mean", t_end).expect("end");
            errors.push((got - want).abs());
        }
        let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        println!("C4 {integrator}: errors {errors:?}, observed orders {orders:.3?}");
        for q in orders {
            assert!((0.8..1.25).contains(&q), "{integrator}: order {q}");
        }
    }
}

/// The error at 10 h of the relaxation of the symmetric plate (600 °C, from 104 MPa,
/// E = 148 919 MPa, the unit model) marched at fixed steps `dt` (h) with `integrator`,
/// against the independent ODE reference ([`relaxation_reference`]).
pub(crate) fn fixed_step_relaxation_error(integrator: &str, dt: f64) -> f64 {
    let (e, s0, t_end) = (148919.0, 104.0, 10.0);
    let law = law(600.0, Hardening::Units);
    let want = relaxation_reference(law.as_ref(), Hardening::Units, e, s0, &[t_end])[0];
    let schedule = "  - load: {factor: 1.0}\n  - hold: {duration: 10.0, control: displacement}";
    let time = format!("{{integrator: {integrator}, fixed_step: true, first_step: {dt}, max_step: {dt}}}");
    let yaml = plate(0.01, "symmetric", 600.0, e, s0, schedule, &time, "units").replace("  times: [1, 10, 100, 1000]", "  times: [10]");
    let (obs, _) = run(&yaml).expect("march");
    (obs.at("stress_axial_mean", t_end).expect("end") - want).abs()
}

/// C4 for `heun` (issue 6: fewer steps at equal accuracy): the same relaxation at fixed steps;
/// the error at 10 h falls like Δt² (second order), and is below the first-order
/// `exponential` error at every step size. Automatic steps at the default tolerance reach the
/// reference with fewer steps than `exponential` and a smaller error.
#[test]
fn issue6_heun_converges_at_second_order() {
    let (e, s0) = (148919.0, 104.0);
    let law = law(600.0, Hardening::Units);
    let error_at = fixed_step_relaxation_error;
    let steps = [0.5, 0.25, 0.125];
    let errors: Vec<f64> = steps.iter().map(|&dt| error_at("heun", dt)).collect();
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("C4 heun: errors {errors:?}, observed orders {orders:.3?}");
    for q in &orders {
        assert!((1.7..2.4).contains(q), "heun: order {q}");
    }
    for (&dt, &eh) in steps.iter().zip(&errors) {
        let ee = error_at("exponential", dt);
        println!("C4 dt = {dt} h: heun {eh:.3e}, exponential {ee:.3e} MPa");
        assert!(eh < 0.2 * ee, "dt {dt}: heun {eh} vs exponential {ee}");
    }
    // Automatic steps, default tolerance, to 1000 h.
    let want = relaxation_reference(law.as_ref(), Hardening::Units, e, s0, &[1000.0])[0];
    let auto = |integrator: &str| {
        let time = format!("{{integrator: {integrator}}}");
        let yaml = plate(0.01, "symmetric", 600.0, e, s0, RELAX, &time, "units");
        let (obs, summary) = run(&yaml).expect("march");
        ((obs.at("stress_axial_mean", 1000.0).expect("end") - want).abs(), summary)
    };
    let (eh, sh) = auto("heun");
    let (ee, se) = auto("exponential");
    println!(
        "C4 automatic: heun {} steps {} solves, error {eh:.3e}; exponential {} steps {} solves, error {ee:.3e} MPa",
        sh.accepted, sh.solves, se.accepted, se.solves
    );
    assert_eq!(sh.solves, 2 * sh.accepted + sh.rejected * 2, "heun: two solves per attempted step");
    assert!(sh.accepted < se.accepted && eh < ee, "heun {} steps {eh}; exponential {} steps {ee}", sh.accepted, se.accepted);
    // Heun's real stability interval is Euler's: a fixed step far beyond it is refused.
    let time = "{integrator: heun, fixed_step: true, first_step: 40.0, max_step: 40.0}";
    let yaml = plate(0.01, "symmetric", 600.0, e, s0, RELAX, time, "units");
    let err = run(&yaml).expect_err("an unstable fixed heun step must fail");
    println!("C4 heun fixed 40 h: {err}");
    assert!(matches!(err, Error::Core(mpscreep_core::Error::Numerics { .. })) && err.to_string().contains("unstable"), "{err}");
}

/// C5: a fixed forward-Euler step far above the explicit limit is detected and reported;
/// automatic steps avoid it and stay accurate.
#[test]
fn c5_explicit_instability_is_detected_not_written() {
    let (e, s0) = (148919.0, 104.0);
    let time = "{integrator: euler, fixed_step: true, first_step: 40.0, max_step: 40.0}";
    let yaml = plate(0.01, "symmetric", 600.0, e, s0, RELAX, time, "units").replace("  times: [1, 10, 100, 1000]", "  times: [1000]");
    let m = common::model(&yaml);
    let march = mpscreep::stages::creep::march(&m.scene, &m.particles, &m.table, faer::Par::Seq, None).expect("march");
    let mut obs = MemoryObserver::default();
    let err = Error::from(march.run(march.initial_state().expect("state"), &mut obs).expect_err("unstable step must fail"));
    let text = err.to_string();
    println!("C5: {text}");
    assert!(matches!(err, Error::Core(mpscreep_core::Error::Numerics { .. })) && text.contains("unstable"), "{text}");
    assert_eq!(err.exit_code(), 1);
    assert_eq!(obs.outputs.len(), 1, "only the preload frame was produced before the failure");
    // The same case with automatic steps completes and matches the reference.
    let time = "{integrator: euler, max_step: 40.0}";
    let yaml = plate(0.01, "symmetric", 600.0, e, s0, RELAX, time, "units");
    let (obs, summary) = run(&yaml).expect("automatic steps avoid the instability");
    let law = law(600.0, Hardening::Units);
    let want = relaxation_reference(law.as_ref(), Hardening::Units, e, s0, &[1000.0])[0];
    let got = obs.at("stress_axial_mean", 1000.0).expect("end");
    println!("C5 automatic euler: {} steps, {} rejected, stress at 1000 h {got:.4} vs {want:.4}", summary.accepted, summary.rejected);
    assert!((got / want - 1.0).abs() < 5e-3);
}

/// Steps land exactly on output times and segment ends.
#[test]
fn steps_land_on_output_times_and_segment_ends() {
    let schedule = "  - load: {factor: 1.0}\n  - hold: {duration: 3.3}\n  - unload: {ramp: 0.7}\n  - hold: {duration: 2.0}";
    let yaml = plate(0.01, "symmetric", 650.0, 144199.0, 88.263, schedule, "{}", "units")
        .replace("  times: [1, 10, 100, 1000]", "  times: [0.5, 3.3, 3.65, 5.0]");
    let (obs, _) = run(&yaml).expect("march");
    let times: Vec<f64> = obs.outputs.iter().map(|o| o.0).collect();
    assert_eq!(times, vec![0.0, 0.5, 3.3, 3.65, 5.0, 6.0]);
    let (ht, lf) = obs.series("load_factor").expect("series");
    for (t, want) in [(3.3, 1.0), (4.0, 0.0), (6.0, 0.0)] {
        assert!(ht.contains(&t), "a step ends at {t}");
        let k = ht.iter().rposition(|x| *x == t).expect("time");
        assert!((lf[k] - want).abs() < 1e-12, "load factor at {t}: {}", lf[k]);
    }
    let k = ht.iter().rposition(|x| *x == 3.65).expect("mid-ramp output");
    assert!((lf[k] - 0.5).abs() < 1e-12, "half way down the ramp: {}", lf[k]);
}

/// The paper's two cases to 10⁴ h with automatic steps (the configs at 2 mm spacing): they
/// complete, report their step statistics, and stay on their references.
#[test]
#[ignore = "release: long verification run (about a minute)"]
fn paper_cases_to_ten_thousand_hours() {
    let times = [1.0, 10.0, 100.0, 1000.0, 10000.0];
    for (config, reference) in
        [("creep_plate_650C_symmetric", "closed form"), ("relaxation_600C", "ODE"), ("creep_plate_650C", "closed form")]
    {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs").join(format!("{config}.yaml"));
        let text = std::fs::read_to_string(&path).expect("config");
        let overrides = vec![
            "particles.spacing=0.002".to_string(),
            "loading.1.hold.duration=10000".to_string(),
            "output.times=[1, 10, 100, 1000, 10000]".to_string(),
        ];
        let scene = mpscreep::config::Scene::from_yaml(&text, &path, &overrides).expect("scene");
        let m = common::model(&scene.to_yaml());
        let march = mpscreep::stages::creep::march(&m.scene, &m.particles, &m.table, faer::Par::Seq, None).expect("march");
        let mut obs = MemoryObserver::default();
        let t0 = std::time::Instant::now();
        let summary = march.run(march.initial_state().expect("state"), &mut obs).expect("completes");
        println!(
            "{config} to 10^4 h: {} accepted, {} rejected, {} solves, steps {:.3e}..{:.3e} h, max creep ratio {:.3}, {:.1} s",
            summary.accepted,
            summary.rejected,
            summary.solves,
            summary.min_step,
            summary.max_step,
            summary.max_creep_ratio,
            t0.elapsed().as_secs_f64()
        );
        assert_eq!(summary.hours, 10000.0);
        let temperature = m.scene.material.temperature.expect("temperature");
        let law = law(temperature, Hardening::Units);
        match reference {
            "ODE" => {
                let want = relaxation_reference(law.as_ref(), Hardening::Units, m.scene.material.e, 104.0, &times);
                for (t, w) in times.iter().zip(&want) {
                    let got = obs.at("stress_axial_mean", *t).expect("output");
                    println!("  t = {t:7} h: stress {got:.4} MPa, ODE {w:.4} MPa ({:+.3} %)", 100.0 * (got / w - 1.0));
                    assert!((got / w - 1.0).abs() < 5e-3);
                }
            }
            _ => {
                for t in times {
                    let got = obs.at("strain_creep_axial_mean", t).expect("output");
                    let w = law.strain(88.263, t);
                    println!("  t = {t:7} h: mean creep strain {got:.6e}, closed form {w:.6e} ({:+.3} %)", 100.0 * (got / w - 1.0));
                    if config.ends_with("symmetric") {
                        assert!((got / w - 1.0).abs() < 5e-3);
                    }
                }
            }
        }
    }
}

/// Issue 13 acceptance, "equilibrium does not drift": on a plate with a hole (quarter model,
/// 304H at 650 °C, remote 88.263 MPa, 1000 h) the scheme accepted there (`variational` on
/// boundary-conforming particles) keeps the body's mean σ_xx, which the tractions fix, within
/// 1e-8 relative of its initial value at every accepted step, and that value is the closed form
/// (1/A) ∮ x t_x ds = t W² / (W² − πa²/4) (1e-9: the clipped cells sum to the exact area and
/// the uniform traction is integrated exactly).
#[test]
fn issue13_creep_at_a_hole_keeps_equilibrium() {
    let (w, a, t) = (0.04, 0.01, 88.263);
    let yaml = format!(
        "version: 1\ngeometry: {{rectangle: {{min: [0, 0], max: [{w}, {w}]}}, holes: [{{circle: {{center: [0, 0], radius: {a}}}}}]}}\n\
         particles: {{spacing: 0.002, boundary_layers: 1}}\nkernel: {{scheme: variational}}\n\
         material: {{plane: stress, E: 144199, nu: 0.3, temperature: 650, creep: {{law: ornl-304h}}}}\n\
         boundary:\n  - {{name: l, edge: {{segment: [[0, {a}], [0, {w}]]}}, symmetry: true}}\n\
         \x20 - {{name: b, edge: {{segment: [[{a}, 0], [{w}, 0]]}}, symmetry: true}}\n  - {{name: r, edge: right, traction: [{t}, 0]}}\n\
         loading:\n{CREEP}\noutput: {{times: [1000], history: {{region: body, axis: x}}}}\n"
    );
    let (obs, summary) = run(&yaml).expect("march");
    let (times, mean) = obs.series("stress_axial_mean").expect("series");
    assert_eq!(*times.last().unwrap(), 1000.0);
    let exact = t * w * w / (w * w - std::f64::consts::PI * a * a / 4.0);
    let drift = mean.iter().map(|m| (m - mean[0]).abs()).fold(0.0f64, f64::max) / mean[0].abs();
    println!(
        "hole, variational, a/l0 = 5: mean σ_xx {:.6} MPa at 0 h (closed form {exact:.6}), largest drift {drift:.2e} over {} steps",
        mean[0], summary.accepted
    );
    assert!(((mean[0] - exact) / exact).abs() < 1e-9, "mean {:.9} vs {exact:.9}", mean[0]);
    assert!(drift <= 1e-8, "drift {drift:.2e}");
    // The creep strain grew: the march did run (the peak creep strain is far above elastic).
    let (_, ceq) = obs.series("strain_creep_eq_max").expect("series");
    assert!(*ceq.last().unwrap() > 1e-3, "creep strain {:e}", ceq.last().unwrap());
}

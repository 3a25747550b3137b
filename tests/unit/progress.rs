//! Issue 16, item 4: the ETA of the creep display (`mpscreep::pipeline::progress`), a pure
//! estimator of the simulated-time rate over the last tens of wall seconds. The clock is the
//! test's: no timed assertions.

use mpscreep::pipeline::progress::{creep_message, show_duration, show_hours, SimRate, RATE_WINDOW};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn issue16_eta_of_a_constant_simulated_rate_is_exact() {
    // 2 simulated hours per wall second from t = 5 h, sampled at uneven intervals (several
    // samples per window gap, and gaps longer than one).
    let mut r = SimRate::new(RATE_WINDOW);
    let mut wall = 0.0;
    r.push(wall, 5.0);
    for k in 0..400 {
        wall += if k % 3 == 0 { 0.05 } else { 1.7 };
        r.push(wall, 5.0 + 2.0 * wall);
        let sim = 5.0 + 2.0 * wall;
        let eta = r.eta(wall, sim, 10_000.0);
        if wall < RATE_WINDOW / 6.0 {
            assert_eq!(eta, None, "at {wall} s: an ETA from less than {} s", RATE_WINDOW / 6.0);
            continue;
        }
        let eta = eta.expect("a rate");
        assert!(close(eta, (10_000.0 - sim) / 2.0), "step {k}: ETA {eta} s, expected {}", (10_000.0 - sim) / 2.0);
    }
    // Between samples (the display asks at every step), the same.
    assert!(close(r.rate(wall + 0.5, 5.0 + 2.0 * (wall + 0.5)).unwrap(), 2.0));
}

#[test]
fn issue16_eta_follows_a_rate_that_changed_within_the_window() {
    // 1 h/s for 100 s, then 10 h/s (the steps have grown): sampled every 0.1 s.
    let sim_at = |w: f64| if w <= 100.0 { w } else { 100.0 + 10.0 * (w - 100.0) };
    let mut r = SimRate::new(RATE_WINDOW);
    let mut rate_at = Vec::new();
    r.push(0.0, 0.0);
    for k in 1..=2000 {
        let wall = k as f64 * 0.1;
        r.push(wall, sim_at(wall));
        if wall >= RATE_WINDOW / 6.0 {
            rate_at.push((wall, r.rate(wall, sim_at(wall)).unwrap()));
        }
    }
    for (wall, rate) in rate_at {
        if wall <= 100.0 {
            assert!(close(rate, 1.0), "at {wall} s: {rate} h/s before the change");
        } else if wall < 100.0 + RATE_WINDOW {
            // Partly the old rate: between the two.
            assert!(rate > 1.0 && rate < 10.0, "at {wall} s: {rate} h/s just after the change");
        } else if wall >= 100.0 + RATE_WINDOW + RATE_WINDOW / 32.0 {
            // The new rate, exactly, one window (and one sample gap) after the change; the
            // average since the start (5.5 h/s at 200 s) would be off by almost half.
            assert!(close(rate, 10.0), "at {wall} s: {rate} h/s a window after the change");
        }
    }
    let (wall, sim) = (200.0, sim_at(200.0));
    assert!(close(r.eta(wall, sim, 5000.0).unwrap(), (5000.0 - sim) / 10.0));
}

#[test]
fn issue16_eta_is_unknown_until_simulated_time_has_passed() {
    let mut r = SimRate::new(RATE_WINDOW);
    assert_eq!(r.eta(0.0, 0.0, 10.0), None);
    r.push(0.0, 0.0);
    assert_eq!(r.eta(0.0, 0.0, 10.0), None, "no wall time has passed");
    r.push(3.0, 0.5);
    assert_eq!(r.eta(3.0, 0.5, 10.0), None, "less than a sixth of the window has passed");
    r = SimRate::new(RATE_WINDOW);
    r.push(0.0, 0.0);
    r.push(6.0, 0.0);
    assert_eq!(r.eta(6.0, 0.0, 10.0), None, "no simulated time has passed");
    r.push(8.0, 1.0);
    assert!(close(r.eta(8.0, 1.0, 10.0).unwrap(), 9.0 * 8.0));
    assert_eq!(r.eta(9.0, 10.0, 10.0), Some(0.0), "finished");
}

#[test]
fn issue16_creep_display_text() {
    assert_eq!(show_duration(42.4), "42 s");
    assert_eq!(show_duration(725.0), "12 min 05 s");
    assert_eq!(show_duration(3.0 * 3600.0 + 7.0 * 60.0 + 20.0), "3 h 07 min");
    assert_eq!(show_duration(2.0 * 86_400.0 + 4.0 * 3600.0), "2 d 04 h");
    assert_eq!(show_hours(0.0), "0");
    assert_eq!(show_hours(0.000_123_4), "1.234e-4");
    assert_eq!(show_hours(12.3456), "12.35");
    assert_eq!(show_hours(10_000.0), "10000");
    assert_eq!(creep_message(12.3456, 10_000.0, 345, 3, Some(4330.0)), "t = 12.35 / 10000 h, 345 steps, 3 rejected, ETA 1 h 12 min");
    assert_eq!(creep_message(0.001, 10.0, 1, 0, None), "t = 0.001000 / 10 h, 1 step, 0 rejected, ETA --");
}

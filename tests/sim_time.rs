//! The time model against hand-computed cases, directly and through the
//! simulated plotter reading bytes.

use glam::DVec3;
use ovoid::device::{DeviceProfile, Machine, SolenoidPen};
use ovoid::sim::simulate;
use ovoid::sim::time::{Planner, junction_speed, trapezoid_time};

use crate::util::profile;

const V: f64 = 50.0; // mm/s
const A: f64 = 200.0; // mm/s²

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9 * b.abs().max(1.0)
}

#[test]
fn single_segment_accelerates_to_cruise() {
    // 100 mm: 0.25 s up to 50 mm/s over 6.25 mm, the same down, and
    // 87.5 mm cruise at 50 mm/s = 1.75 s. Total 2.25 s.
    assert!(close(trapezoid_time(100.0, 0.0, 0.0, V, A), 2.25));
    let mut p = Planner::new(0.05);
    p.push(DVec3::new(60.0, 80.0, 0.0), V, A);
    assert!(close(p.total(), 2.25));
}

#[test]
fn short_segment_is_a_triangle() {
    // 10 mm < 12.5 mm needed to reach cruise: peak sqrt(a·L) = sqrt(2000)
    // = 44.7214 mm/s, time 2·peak/a = 0.447214 s.
    let want = 2.0 * (A * 10.0f64).sqrt() / A;
    assert!(close(want, 0.447_213_595_499_958));
    assert!(close(trapezoid_time(10.0, 0.0, 0.0, V, A), want));
    let mut p = Planner::new(0.05);
    p.push(DVec3::new(0.0, 10.0, 0.0), V, A);
    assert!(close(p.total(), want));
}

#[test]
fn right_angle_corner_slows_to_the_junction_speed() {
    // Junction deviation 0.05 mm, 90° corner: s = sin 45° = 0.707107,
    // v_j² = a·δ·s/(1−s) = 200·0.05·2.414214 = 24.14214, v_j = 4.913465.
    let d = 0.05;
    let s = (0.5f64).sqrt();
    let vj = (A * d * s / (1.0 - s)).sqrt();
    assert!((vj - 4.913_465).abs() < 1e-6);
    assert!(close(junction_speed(DVec3::X, DVec3::Y, A, d), vj));
    // Each 100 mm leg: 0.25 s accelerating (6.25 mm), decelerating to v_j
    // over (V²−v_j²)/2a mm in (V−v_j)/a s, cruising the rest.
    let dec_d = (V * V - vj * vj) / (2.0 * A);
    let leg = 0.25 + (V - vj) / A + (100.0 - 6.25 - dec_d) / V;
    assert!((2.0 * leg - 4.453_279).abs() < 1e-5, "{}", 2.0 * leg);
    let mut p = Planner::new(d);
    p.push(DVec3::new(100.0, 0.0, 0.0), V, A);
    p.push(DVec3::new(0.0, 100.0, 0.0), V, A);
    assert!(close(p.total(), 2.0 * leg));
}

fn hp_profile(down: f64, up: f64, change: f64) -> DeviceProfile {
    let mut p = profile("hp7550a");
    p.motion.draw_speed_mm_s = V;
    p.motion.travel_speed_mm_s = V;
    p.motion.draw_accel_mm_s2 = A;
    p.motion.travel_accel_mm_s2 = A;
    p.motion.junction_deviation_mm = 0.05;
    let Machine::Hpgl(m) = &mut p.machine else {
        panic!("the hp7550a speaks HP-GL");
    };
    m.pen = SolenoidPen {
        down_delay_s: down,
        up_delay_s: up,
    };
    m.pen_change_s = change;
    p
}

#[test]
fn simulator_clock_from_hpgl_bytes() {
    // 4000 units = 100 mm drawn at 50 mm/s: 2.25 s, plus pen down 0.1 s and
    // up 0.2 s, plus a pen change of 1 s.
    let p = hp_profile(0.1, 0.2, 1.0);
    let r = simulate(b"IN;SP1;PU0,0;PD4000,0;PU;", &p);
    assert!(r.errors().next().is_none(), "{:?}", r.messages);
    assert!(close(r.time_s, 2.25 + 0.1 + 0.2 + 1.0), "{}", r.time_s);
    // A right-angle corner inside one PD, no pen delays.
    let p = hp_profile(0.0, 0.0, 0.0);
    let r = simulate(b"IN;PU0,0;PD4000,0,4000,4000;PU;", &p);
    let s = (0.5f64).sqrt();
    let vj = (A * 0.05 * s / (1.0 - s)).sqrt();
    let leg = 0.25 + (V - vj) / A + (100.0 - 6.25 - (V * V - vj * vj) / (2.0 * A)) / V;
    assert!(close(r.time_s, 2.0 * leg), "{} vs {}", r.time_s, 2.0 * leg);
    // A pen lift between the legs stops the pen: two separate 2.25 s moves.
    let r = simulate(b"IN;PU0,0;PD4000,0;PU;PD4000,4000;PU;", &p);
    assert!(close(r.time_s, 4.5), "{}", r.time_s);
    assert_eq!((r.record.pen_downs, r.record.strokes.len()), (2, 2));
}

#[test]
fn gcode_dwell_units_differ_between_grbl_and_marlin() {
    let grbl = simulate(b"G4 P1.5\n", &profile("grbl-servo"));
    let marlin = simulate(b"G4 P1500\n", &profile("marlin-servo"));
    assert!(
        close(grbl.time_s, 1.5) && close(marlin.time_s, 1.5),
        "{} {}",
        grbl.time_s,
        marlin.time_s
    );
    // 100 mm at F3000 (50 mm/s) with Grbl at 1000 mm/s²: 0.05 s and 1.25 mm
    // each way, 97.5 mm cruise = 1.95 s; total 2.05 s.
    let mut p = profile("grbl-servo");
    p.motion.draw_accel_mm_s2 = 1000.0;
    let r = simulate(
        b"G21\nG90\nG0 X10 Y10\nM3 S1000\nG1 X110 Y10 F3000\nM5\n",
        &p,
    );
    let travel = trapezoid_time(
        200f64.sqrt(),
        0.0,
        0.0,
        p.motion.travel_speed_mm_s,
        p.motion.travel_accel_mm_s2,
    );
    assert!(
        close(r.time_s, travel + 2.05),
        "{} vs {}",
        r.time_s,
        travel + 2.05
    );
    assert!(close(r.record.pen_down_mm, 100.0));
}

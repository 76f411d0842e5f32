//! Round trip: sheets → writer → bytes → simulated plotter. The simulator's
//! recorded pen-down motion must equal the polylines carried onto the device
//! by an independent formula (origin and unit from the profile's numbers),
//! rounded to the device's grid, with no point outside the hard-clip range
//! and no device report.

use glam::DVec2;
use ovoid::device::{DeviceProfile, JobOptions, PaperSpec, Protocol, write_job};
use ovoid::geom::Polyline;
use ovoid::page::{Paper, Sheet};
use ovoid::sim::{SimReport, simulate_on};
use proptest::prelude::*;

use crate::util::{self, assert_mentions, paper_of, profile, registry};

/// The oracle: page mm → device units for an unrotated paper, rounded to
/// the device grid (1 plotter unit, or 10^-decimals mm).
fn oracle(profile: &DeviceProfile, paper: &PaperSpec, p: DVec2) -> (DVec2, DVec2) {
    assert_eq!(
        paper.rotation.degrees(),
        0,
        "the oracle covers unrotated papers"
    );
    let exact = (p - DVec2::new(paper.origin_mm[0], paper.origin_mm[1])) / profile.unit_mm;
    let q = match profile.protocol() {
        Protocol::Hpgl => 1.0,
        Protocol::Gcode => 10f64.powi(-(profile.gcode().unwrap().decimals as i32)),
    };
    (exact, (exact / q).round() * q)
}

/// The hard-clip area on the page, mm, from the profile's numbers.
fn clip_on_page(profile: &DeviceProfile, paper: &PaperSpec) -> (DVec2, DVec2) {
    let o = DVec2::new(paper.origin_mm[0], paper.origin_mm[1]);
    let u = profile.unit_mm;
    (
        o + DVec2::new(paper.x_range[0], paper.y_range[0]) * u,
        o + DVec2::new(paper.x_range[1], paper.y_range[1]) * u,
    )
}

fn sheet_on(paper: &PaperSpec, layers: Vec<Vec<Polyline>>) -> Sheet {
    let named = layers
        .into_iter()
        .enumerate()
        .map(|(i, lines)| (format!("layer{i}"), lines));
    util::sheet_on(paper_of(paper), named)
}

/// Check one simulated sheet against the sheet's polylines.
fn check(
    profile: &DeviceProfile,
    paper: &PaperSpec,
    sheet: &Sheet,
    report: &SimReport,
    sheet_index: u32,
) {
    let ctx = format!("{} on {}", profile.name, paper.name);
    assert!(
        report.messages.is_empty(),
        "{ctx}: device reported {:?}",
        report.messages
    );
    let q = match profile.protocol() {
        Protocol::Hpgl => 1.0,
        Protocol::Gcode => 10f64.powi(-(profile.gcode().unwrap().decimals as i32)),
    };
    let mut expected: Vec<(u32, Vec<DVec2>, Vec<DVec2>)> = Vec::new();
    for (li, layer) in sheet.layers.iter().enumerate() {
        for line in &layer.lines {
            let mut rounded: Vec<DVec2> = Vec::new();
            let mut exact: Vec<DVec2> = Vec::new();
            for p in line.stroke_points() {
                let (e, r) = oracle(profile, paper, p);
                if rounded.last().is_none_or(|l| l.distance(r) > q * 1e-3) {
                    rounded.push(r);
                    exact.push(e);
                }
            }
            // A colour layer's pen: its number in order of first use, the
            // colours past the stalls sharing the last (--swap-pens); an
            // uncoloured layer's: the next pen (--pen-per-layer).
            let pen = match layer.number {
                Some(n) if layer.colour.is_some() => (n as u32).min(profile.pens),
                _ => 1 + li as u32 % profile.pens,
            };
            if !rounded.is_empty() {
                expected.push((pen, rounded, exact));
            }
        }
    }
    let strokes: Vec<_> = report
        .record
        .strokes
        .iter()
        .filter(|s| s.sheet == sheet_index)
        .collect();
    assert_eq!(strokes.len(), expected.len(), "{ctx}: stroke count");
    for (k, (s, (pen, rounded, exact))) in strokes.iter().zip(&expected).enumerate() {
        assert_eq!(
            s.points.len(),
            rounded.len(),
            "{ctx}: stroke {k} points {:?} vs {:?}",
            s.points,
            rounded
        );
        for ((got, want), ex) in s.points.iter().zip(rounded).zip(exact) {
            assert!(
                got.distance(*want) <= q * 1e-3,
                "{ctx}: stroke {k}: {got} vs {want}"
            );
            assert!(
                (*got - *ex).abs().max_element() <= 0.5 * q + 1e-9,
                "{ctx}: stroke {k}: {got} more than half a unit from {ex}"
            );
        }
        if profile.protocol() == Protocol::Hpgl {
            assert_eq!(s.pen, *pen, "{ctx}: stroke {k} pen");
        }
    }
    let inside = |p: DVec2| {
        p.x >= paper.x_range[0]
            && p.x <= paper.x_range[1]
            && p.y >= paper.y_range[0]
            && p.y <= paper.y_range[1]
    };
    for s in &report.record.strokes {
        assert!(
            s.points.iter().all(|&p| inside(p)),
            "{ctx}: stroke outside the hard clip"
        );
    }
    for t in &report.record.travels {
        assert!(
            inside(t.to),
            "{ctx}: travel to {} outside the hard clip",
            t.to
        );
    }
}

/// Layer i drawn with pen 1 + i % pens, as the round trip expects.
fn per_layer() -> JobOptions {
    JobOptions {
        pen_per_layer: true,
        ..JobOptions::default()
    }
}

#[test]
fn by_default_every_layer_is_drawn_with_pen_1() {
    let profile = &profile("hp7475a");
    let paper = &profile.papers[0];
    let sheet = sheet_on(paper, hand_made(paper, profile));
    assert!(
        sheet.layers.len() > 1,
        "the hand-made sheet has several layers"
    );
    let job = write_job(
        std::slice::from_ref(&sheet),
        profile,
        &JobOptions::default(),
    )
    .unwrap();
    let report = simulate_on(job.stream_bytes(), profile, &paper.name).unwrap();
    assert!(!report.record.strokes.is_empty());
    assert!(report.record.strokes.iter().all(|s| s.pen == 1));
    let text = String::from_utf8_lossy(job.stream_bytes());
    assert_eq!(
        text.matches("SP").count(),
        2,
        "one SP1 to start, one SP0 to store: {text}"
    );
    assert_mentions(&text, &["SP1;", "SP0;"]);
}

fn run_one(profile: &DeviceProfile, paper: &PaperSpec, layers: Vec<Vec<Polyline>>) {
    let sheet = sheet_on(paper, layers);
    let job = write_job(std::slice::from_ref(&sheet), profile, &per_layer())
        .unwrap_or_else(|e| panic!("{}: {e}", profile.name));
    // No instruction (HP-GL) or line (G-code) longer than the device takes.
    let limit = match profile.protocol() {
        Protocol::Hpgl => profile.serial.buffer_bytes,
        Protocol::Gcode => profile.serial.max_line_bytes.unwrap(),
    };
    for c in &job.commands {
        assert!(
            c.len <= limit,
            "{}: command of {} bytes",
            profile.name,
            c.len
        );
    }
    let files = job.files();
    assert_eq!(files.len(), 1);
    let report = simulate_on(&files[0], profile, &paper.name).unwrap();
    check(profile, paper, &sheet, &report, 0);
    // The stream (with sync points) draws the same.
    let stream = simulate_on(job.stream_bytes(), profile, &paper.name).unwrap();
    assert_eq!(stream.record.strokes, report.record.strokes);
}

fn hand_made(paper: &PaperSpec, profile: &DeviceProfile) -> Vec<Vec<Polyline>> {
    let (lo, hi) = clip_on_page(profile, paper);
    let at = |fx: f64, fy: f64| lo + (hi - lo) * DVec2::new(fx, fy);
    let square = Polyline::closed(vec![at(0.1, 0.1), at(0.3, 0.1), at(0.3, 0.3), at(0.1, 0.3)]);
    let dot = Polyline::open(vec![at(0.5, 0.5)]);
    let repeated = Polyline::open(vec![at(0.6, 0.6), at(0.6, 0.6), at(0.7, 0.6), at(0.7, 0.6)]);
    // Along the whole hard-clip border, corners exactly on the limits.
    let border = Polyline::closed(vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)]);
    // A long wiggle: many short segments, to split PD instructions.
    let wiggle = Polyline::open(
        (0..600)
            .map(|i| {
                let t = i as f64 / 599.0;
                at(0.05 + 0.9 * t, 0.5 + 0.2 * (t * 40.0).sin())
            })
            .collect(),
    );
    let tiny = Polyline::open(vec![at(0.8, 0.2), at(0.8, 0.2) + DVec2::new(0.003, 0.0)]);
    vec![
        vec![square, dot, repeated],
        vec![border, wiggle],
        vec![],
        vec![tiny],
    ]
}

#[test]
fn hand_made_sheets_round_trip_on_every_profile_and_paper() {
    let reg = registry();
    for profile in reg.iter() {
        for paper in &profile.papers {
            run_one(profile, paper, hand_made(paper, profile));
        }
    }
}

#[test]
fn several_sheets_feed_or_split_into_files() {
    let reg = registry();
    for profile in reg.iter() {
        let paper = &profile.papers[0];
        let a = sheet_on(paper, hand_made(paper, profile));
        let b = sheet_on(paper, vec![hand_made(paper, profile).remove(0)]);
        let job = write_job(&[a.clone(), b.clone()], profile, &per_layer()).unwrap();
        assert_eq!(job.sheets.len(), 2);
        let files = job.files();
        if profile.sheet_feeder {
            assert_eq!(files.len(), 1, "{}", profile.name);
            let r = simulate_on(&files[0], profile, &paper.name).unwrap();
            assert_eq!(r.record.sheets, 2);
            check(profile, paper, &a, &r, 0);
            check(profile, paper, &b, &r, 1);
        } else {
            assert_eq!(files.len(), 2, "{}", profile.name);
            for (f, s) in files.iter().zip([&a, &b]) {
                check(
                    profile,
                    paper,
                    s,
                    &simulate_on(f, profile, &paper.name).unwrap(),
                    0,
                );
            }
            assert!(
                job.commands
                    .iter()
                    .any(|c| c.kind == ovoid::device::CommandKind::Pause)
            );
        }
        assert!(
            job.sync_points().count() >= 2,
            "{}: a sync point between sheets and at the end",
            profile.name
        );
    }
}

/// Layers of (unit-square points, closed) polylines.
type ArbLayers = Vec<Vec<(Vec<(f64, f64)>, bool)>>;

fn arb_layers() -> impl Strategy<Value = ArbLayers> {
    let line = (
        proptest::collection::vec((0.0f64..=1.0, 0.0f64..=1.0), 1..25),
        any::<bool>(),
    );
    proptest::collection::vec(proptest::collection::vec(line, 0..8), 1..4)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_sheets_round_trip(layers in arb_layers(), which in 0usize..64) {
        let reg = registry();
        let profiles: Vec<&DeviceProfile> = reg.iter().collect();
        for profile in profiles {
            let paper = &profile.papers[which % profile.papers.len()];
            let (lo, hi) = clip_on_page(profile, paper);
            let lines: Vec<Vec<Polyline>> = layers
                .iter()
                .map(|l| {
                    l.iter()
                        .map(|(pts, closed)| Polyline {
                            points: pts.iter().map(|&(x, y)| lo + (hi - lo) * DVec2::new(x, y)).collect(),
                            closed: *closed,
                        })
                        .collect()
                })
                .collect();
            run_one(profile, paper, lines);
        }
    }
}

/// A sheet of `paper` with one layer `l` holding one line from `a` to `b`.
fn one_line_on(paper: Paper, a: DVec2, b: DVec2) -> Sheet {
    util::sheet_on(paper, [("l", vec![Polyline::open(vec![a, b])])])
}

#[test]
fn portrait_sheet_turns_a_quarter_onto_landscape_paper() {
    // HP 7475A A4 is loaded landscape (297 x 210), origin (10, 4) mm,
    // 0.02488 mm units. A portrait sheet point (x, y) lies on the paper at
    // (y, 210 - x), so device = ((y - 10) / u, (206 - x) / u).
    let hp = &profile("hp7475a");
    let a4_portrait = Paper::new("a4", 210.0, 297.0);
    let sheet = one_line_on(
        a4_portrait,
        DVec2::new(20.0, 30.0),
        DVec2::new(100.0, 250.0),
    );
    let job = write_job(std::slice::from_ref(&sheet), hp, &JobOptions::default()).unwrap();
    let r = simulate_on(&job.files()[0], hp, "a4").unwrap();
    assert!(r.messages.is_empty(), "{:?}", r.messages);
    let u: f64 = 0.02488;
    let want = [
        DVec2::new(((30.0 - 10.0) / u).round(), ((206.0 - 20.0) / u).round()),
        DVec2::new(((250.0 - 10.0) / u).round(), ((206.0 - 100.0) / u).round()),
    ];
    assert_eq!(r.record.strokes[0].points, want);
    // Back on the page the simulator's record is in paper (landscape) mm.
    let back = r.record.strokes_mm()[0][0];
    assert!(back.distance(DVec2::new(30.0, 190.0)) < u, "{back}");
}

#[test]
fn a_smaller_sheet_on_a_named_paper_sits_at_its_lower_left() {
    let hp = &profile("hp7550a");
    let postcard = Paper::new("postcard", 148.0, 105.0);
    let sheet = one_line_on(postcard, DVec2::new(30.0, 20.0), DVec2::new(50.0, 20.0));
    assert!(
        write_job(std::slice::from_ref(&sheet), hp, &JobOptions::default()).is_err(),
        "no paper matches a postcard"
    );
    let opts = JobOptions {
        paper: Some("a3".into()),
        ..JobOptions::default()
    };
    let job = write_job(std::slice::from_ref(&sheet), hp, &opts).unwrap();
    let r = simulate_on(&job.files()[0], hp, "a3").unwrap();
    // A3 origin (20, 12) mm, 0.025 mm units: (30, 20) -> (400, 320).
    assert_eq!(
        r.record.strokes[0].points,
        [DVec2::new(400.0, 320.0), DVec2::new(1200.0, 320.0)]
    );
}

/// Every bundled deck on every profile: the frames tiled on the device's
/// first paper (as loaded, unrotated, so the oracle applies), fitted inside
/// its hard-clip area, written, and read back by the simulated plotter.
#[test]
fn every_deck_round_trips_on_every_profile() {
    use ovoid::render::{self, Detail, Layout, RenderOptions};
    let decks = util::decks();
    assert!(decks.len() >= 5, "{decks:?}");
    let reg = registry();
    for path in &decks {
        let deck = ovoid::deck::parse_file(path).unwrap();
        let base = RenderOptions {
            detail: Detail::Points(32),
            layout: Layout::Tile("6x8".parse().unwrap()),
            ..RenderOptions::default()
        };
        let frames = render::render_frames(&deck, &base).unwrap();
        for profile in reg.iter() {
            let paper = &profile.papers[0];
            let opts = RenderOptions {
                paper: paper_of(paper),
                ..base.clone()
            };
            let opts = render::fit_to_device(&opts, profile).unwrap();
            let sheets = render::compose(&frames, &opts).unwrap();
            // Pens by colour for a coloured deck (swapped past the stalls),
            // else a pen per layer.
            let pens = if ovoid::script::has_colour(&deck.actions) {
                JobOptions {
                    swap_pens: true,
                    ..JobOptions::default()
                }
            } else {
                per_layer()
            };
            let job = write_job(&sheets, profile, &pens)
                .unwrap_or_else(|e| panic!("{} on {}: {e}", path.display(), profile.name));
            let files = job.files();
            for (i, sheet) in sheets.iter().enumerate() {
                let bytes = if files.len() == 1 {
                    &files[0]
                } else {
                    &files[i]
                };
                let report = simulate_on(bytes, profile, &paper.name).unwrap();
                // One file for all sheets (a sheet feeder): sheet i is the i-th fed.
                let sheet_index = if files.len() == 1 { i as u32 } else { 0 };
                check(profile, paper, sheet, &report, sheet_index);
            }
        }
    }
}

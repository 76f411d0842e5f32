//! Every line the G-code writer emits parses with the independent `gcode`
//! crate without diagnostics, and fits the firmware's line limit.

use glam::DVec2;
use ovoid::colour::Rgb;
use ovoid::device::{JobOptions, Protocol, write_job};
use ovoid::geom::Polyline;
use ovoid::page::Sheet;
use proptest::prelude::*;

use crate::util::{a4_sheet, registry};

fn check_all_lines(text: &str, max_line: usize, ctx: &str) {
    for (n, line) in text.split_inclusive('\n').enumerate() {
        assert!(
            line.ends_with('\n'),
            "{ctx}: line {} lacks a newline",
            n + 1
        );
        assert!(
            line.len() <= max_line,
            "{ctx}: line {} is {} bytes: {line:?}",
            n + 1,
            line.len()
        );
        let body = line.trim_end();
        if body.is_empty() {
            continue;
        }
        let program =
            gcode::parse(body).unwrap_or_else(|d| panic!("{ctx}: line {} {body:?}: {d:?}", n + 1));
        let codes: usize = program.blocks.iter().map(|b| b.codes.len()).sum();
        assert_eq!(
            codes,
            1,
            "{ctx}: line {} {body:?} should hold one command",
            n + 1
        );
    }
}

/// Two layers of the same lines; in two colours (a pen change between
/// them on a one-pen device) when `coloured`.
fn sheet(lines: Vec<Polyline>, coloured: bool) -> Sheet {
    let mut s = a4_sheet(vec![("one", lines.clone()), ("two", lines)]);
    if coloured {
        for (i, l) in s.layers.iter_mut().enumerate() {
            l.colour = Some(Rgb::new(200, 40 * i as u8, 40));
            l.number = Some(i + 1);
        }
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn emitted_gcode_parses_line_by_line(
        lines in proptest::collection::vec(proptest::collection::vec((5.0f64..292.0, 5.0f64..205.0), 1..20), 1..10),
        pause in any::<bool>(),
    ) {
        let reg = registry();
        let polys: Vec<Polyline> = lines
            .into_iter()
            .map(|pts| Polyline::open(pts.into_iter().map(|(x, y)| DVec2::new(x, y)).collect()))
            .collect();
        let s = sheet(polys, pause);
        for profile in reg.iter().filter(|p| p.protocol() == Protocol::Gcode) {
            let opts = JobOptions::default();
            let job = write_job(&[s.clone(), s.clone()], profile, &opts).unwrap();
            let max = profile.serial.max_line_bytes.unwrap();
            check_all_lines(std::str::from_utf8(job.stream_bytes()).unwrap(), max, &profile.name);
            // Grbl's own limit: 80 bytes including the newline.
            if profile.dialect() == Some(ovoid::device::Dialect::Grbl) {
                prop_assert_eq!(max, 80);
            }
        }
    }
}

//! What a plotter would draw: a sheet written as the device's job (HP-GL or
//! G-code), run through the simulated plotter, and the motion it recorded
//! brought back onto the page, with the estimated plot time.
//!
//! The preview is drawn from the simulator's record, not from the sheet, so
//! it shows what the device does with the bytes: its rounding to device
//! units, its own pen-up moves (from its home, and to its park position),
//! and anything cut off at the hard-clip limits.

use glam::DVec2;

use super::travel::{Move, TravelOverlay};
use super::{Image, PreviewError, PreviewOptions, overlay_svg, rasterize_svg};
use crate::device::{DeviceError, DeviceProfile, JobOptions, Placement, write_job};
use crate::geom::Polyline;
use crate::page::{Layer, Sheet};
use crate::sim;

/// A sheet as the simulated plotter drew it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPreview {
    /// What the pens drew, in the sheet's page mm: a layer per pen, in the
    /// order the pens were first used, each in drawing order.
    pub sheet: Sheet,
    /// The pen of each layer.
    pub pens: Vec<u32>,
    /// Every pen-up move the device made, page mm, in order.
    pub moves: Vec<Move>,
    /// Where each pen-down stroke starts, page mm, in drawing order.
    pub starts: Vec<DVec2>,
    /// Estimated plot time, seconds.
    pub time_s: f64,
    /// Pen-down and pen-up distance, mm.
    pub pen_down_mm: f64,
    /// Pen-up distance, mm.
    pub pen_up_mm: f64,
    /// What the device reported as errors (a correct job has none).
    pub device_errors: Vec<String>,
    /// Pen changes: a carousel's selections, or the operator's on a
    /// one-pen device.
    pub pen_changes: usize,
    /// Whether the operator makes them (a one-pen device's pauses).
    pub by_operator: bool,
    /// Seconds they take (the operator's own time not counted).
    pub pen_change_s: f64,
}

/// Write `sheet` as `profile`'s job (with `job`'s options: the paper, or
/// the one that matches the sheet; clipping; pens), run it through the
/// simulated plotter and bring its motion back to page mm. Refused, as a
/// real job would be, when the drawing leaves the device's hard-clip area
/// and `job.clip` is off.
pub fn simulate_sheet(
    sheet: &Sheet,
    profile: &DeviceProfile,
    job: &JobOptions,
) -> Result<PlotPreview, DeviceError> {
    let placement = Placement::new(profile, &sheet.paper, job.paper.as_deref())?;
    let job = write_job(
        std::slice::from_ref(sheet),
        profile,
        &JobOptions {
            paper: Some(placement.paper.name.clone()),
            ..job.clone()
        },
    )?;
    let by_operator = job
        .commands
        .iter()
        .any(|c| matches!(c.kind, crate::device::CommandKind::ChangePen { .. }));
    let report = if by_operator {
        // Command by command, for the operator's pen changes.
        sim::simulate_job(&job, profile, &placement.paper.name)?
    } else {
        sim::simulate_paper(&job.files().concat(), profile, &placement.paper)
    };
    let rec = &report.record;
    // A coloured sheet's strokes in their colours: the job draws the
    // layers' lines in order, one stroke each (unless clipping split them).
    let colours: Vec<Option<crate::colour::Rgb>> = sheet
        .layers
        .iter()
        .flat_map(|l| l.lines.iter().map(move |_| l.colour))
        .collect();
    let coloured = colours.iter().any(Option::is_some)
        && colours.len() == rec.strokes.iter().filter(|s| s.sheet == 0).count();
    let page = |d: DVec2| placement.to_page(d);
    let mut pens: Vec<u32> = Vec::new();
    let mut layers: Vec<Layer> = Vec::new();
    let mut starts = Vec::new();
    for (k, s) in rec.strokes.iter().filter(|s| s.sheet == 0).enumerate() {
        let line = Polyline::open(s.points.iter().map(|&p| page(p)).collect());
        starts.extend(line.points.first().copied());
        let colour = if coloured { colours[k] } else { None };
        let i = match (0..layers.len()).find(|&i| pens[i] == s.pen && layers[i].colour == colour) {
            Some(i) => i,
            None => {
                pens.push(s.pen);
                let mut layer = Layer::new(format!("pen {}", s.pen), Vec::new());
                layer.colour = colour;
                layers.push(layer);
                layers.len() - 1
            }
        };
        layers[i].lines.push(line);
    }
    let moves = rec
        .travels
        .iter()
        .filter(|t| t.sheet == 0)
        .map(|t| Move {
            from: page(t.from),
            to: page(t.to),
        })
        .collect();
    Ok(PlotPreview {
        sheet: Sheet {
            paper: sheet.paper.clone(),
            layers,
        },
        pens,
        moves,
        starts,
        time_s: report.time_s,
        pen_down_mm: rec.pen_down_mm,
        pen_up_mm: rec.pen_up_mm,
        device_errors: report.errors().map(ToString::to_string).collect(),
        pen_changes: if by_operator {
            rec.operator_pen_changes
        } else {
            rec.pen_changes
        },
        by_operator,
        pen_change_s: rec.pen_change_s,
    })
}

/// The colour a preview gives pen `n` (1-based) when more than one pen
/// draws: black, red, blue, green, purple, orange, brown, pink, then round again.
pub fn pen_colour(n: u32) -> &'static str {
    const COLOURS: [&str; 8] = [
        "#000000", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
    ];
    COLOURS[(n.max(1) as usize - 1) % COLOURS.len()]
}

/// A duration as `m:ss`, or `h:mm:ss` from an hour on, to the nearest
/// second (what the seven-segment glyphs can draw).
pub fn clock(seconds: f64) -> String {
    let t = if seconds.is_finite() {
        seconds.max(0.0).round() as u64
    } else {
        0
    };
    let (h, m, s) = (t / 3600, t / 60 % 60, t % 60);
    if h > 0 {
        format!("{h}:{m:02}:{s:02}")
    } else {
        format!("{m}:{s:02}")
    }
}

/// The preview of a simulated plot: the strokes the device drew, its pen-up
/// moves when `opts.travel`, and the plot time in the top-left corner
/// (unless `opts.note` says something else). When more than one pen draws,
/// each pen's strokes get [`pen_colour`] (unless `opts.layer_colours` is set).
pub fn plot_image(plot: &PlotPreview, opts: &PreviewOptions) -> Result<Image, PreviewError> {
    let colours = if plot.pens.len() > 1 && opts.layer_colours.is_empty() {
        plot.pens
            .iter()
            .map(|&p| pen_colour(p).to_string())
            .collect()
    } else {
        opts.layer_colours.clone()
    };
    let opts = PreviewOptions {
        note: opts.note.clone().or_else(|| Some(clock(plot.time_s))),
        layer_colours: colours,
        ..opts.clone()
    };
    let overlay = TravelOverlay::from_moves(&plot.moves, &plot.starts, opts.digit_mm());
    rasterize_svg(
        overlay_svg(&plot.sheet, Some(&overlay), &opts).as_bytes(),
        opts.dpi,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::DeviceRegistry;
    use crate::page::Paper;

    #[test]
    fn clock_reads_minutes_and_hours() {
        assert_eq!(clock(0.0), "0:00");
        assert_eq!(clock(59.4), "0:59");
        assert_eq!(clock(59.6), "1:00");
        assert_eq!(clock(61.0), "1:01");
        assert_eq!(clock(3725.0), "1:02:05");
        assert_eq!(clock(-3.0), "0:00");
        assert_eq!(clock(f64::NAN), "0:00");
    }

    /// The built-in HP 7475A profile.
    fn hp7475a() -> DeviceProfile {
        DeviceRegistry::builtin()
            .unwrap()
            .get("hp7475a")
            .unwrap()
            .clone()
    }

    fn square_sheet() -> Sheet {
        let v = DVec2::new;
        Sheet {
            paper: Paper::new("a4", 210.0, 297.0),
            layers: vec![Layer::new(
                "frame 0001",
                vec![
                    Polyline::closed(vec![
                        v(50.0, 50.0),
                        v(60.0, 50.0),
                        v(60.0, 60.0),
                        v(50.0, 60.0),
                    ]),
                    Polyline::open(vec![v(100.0, 100.0), v(130.0, 140.0)]),
                ],
            )],
        }
    }

    /// The plotter draws what was asked, to within its unit: a 10 mm square
    /// (40 mm of pen-down) and a 3-4-5 line of 50 mm, 90 mm in all.
    #[test]
    fn simulated_plot_matches_the_sheet() {
        let reg = DeviceRegistry::builtin().unwrap();
        let mut plotted: Vec<String> = Vec::new();
        for name in reg.names() {
            let profile = reg.get(&name).unwrap();
            let plot = match simulate_sheet(&square_sheet(), profile, &JobOptions::default()) {
                Ok(p) => p,
                // A device without an A4-sized paper refuses the sheet.
                Err(DeviceError::Paper { .. }) => continue,
                Err(e) => panic!("{name}: {e}"),
            };
            assert!(
                plot.device_errors.is_empty(),
                "{name}: {:?}",
                plot.device_errors
            );
            assert!(
                (plot.pen_down_mm - 90.0).abs() < 0.1,
                "{name}: {}",
                plot.pen_down_mm
            );
            let unit = profile.unit_mm.max(1e-3);
            assert_eq!(plot.pens.len(), 1, "{name}: one pen throughout");
            let lines = &plot.sheet.layers[0].lines;
            assert_eq!(lines.len(), 2, "{name}: two strokes");
            assert!(lines[0].points[0].distance(DVec2::new(50.0, 50.0)) <= 2.0 * unit);
            assert!(lines[1].points[0].distance(DVec2::new(100.0, 100.0)) <= 2.0 * unit);
            assert_eq!(plot.starts.len(), 2);
            // At least the drawing time at full speed: 90 mm at draw speed.
            let lower = 90.0 / profile.motion.draw_speed_mm_s;
            assert!(
                plot.time_s >= lower && plot.time_s.is_finite(),
                "{name}: {}",
                plot.time_s
            );
            // The pen-up moves reach both strokes' starts.
            for s in &plot.starts {
                assert!(
                    plot.moves.iter().any(|m| m.to.distance(*s) < 1e-6),
                    "{name}"
                );
            }
            plotted.push(name);
        }
        assert!(plotted.len() >= 3, "only {plotted:?} took an A4 sheet");
    }

    #[test]
    fn plot_image_shows_the_time() {
        let profile = &hp7475a();
        let plot = simulate_sheet(&square_sheet(), profile, &JobOptions::default()).unwrap();
        let opts = PreviewOptions {
            dpi: 25.4,
            ..PreviewOptions::default()
        };
        let img = plot_image(&plot, &opts).unwrap();
        assert_eq!((img.width, img.height), (210, 297));
        // The note is blue strokes near the top-left corner (y down from 0).
        let bluish = |p: [u8; 4]| p[2] > p[0].saturating_add(40);
        let near_corner = (0..20).any(|y| (0..30).any(|x| img.pixel(x, y).is_some_and(bluish)));
        assert!(near_corner, "the plot time is drawn in the corner");
    }

    /// Two layers, a pen each: the strokes come back in two layers, pen 1
    /// black and pen 2 red.
    #[test]
    fn each_pen_gets_its_colour() {
        let profile = &hp7475a();
        let mut sheet = square_sheet();
        let second = sheet.layers[0].lines.pop().unwrap();
        sheet.layers.push(Layer::new("frame 0002", vec![second]));
        let job = JobOptions {
            pen_per_layer: true,
            ..JobOptions::default()
        };
        let plot = simulate_sheet(&sheet, profile, &job).unwrap();
        assert_eq!(plot.pens, vec![1, 2]);
        assert_eq!(plot.sheet.layers[1].lines.len(), 1);
        assert_eq!(
            (pen_colour(1), pen_colour(2), pen_colour(9)),
            ("#000000", "#d62728", "#000000")
        );
        let opts = PreviewOptions {
            dpi: 25.4,
            stroke_width: Some(1.0),
            ..PreviewOptions::default()
        };
        let img = plot_image(&plot, &opts).unwrap();
        // The 3-4-5 line from (100, 100) to (130, 140) mm passes (115, 120):
        // 177 pixels from the top at one pixel a mm.
        let red = (175..=179).any(|y| {
            (113..=117).any(|x| {
                img.pixel(x, y)
                    .is_some_and(|p| p[0] > p[2].saturating_add(60))
            })
        });
        assert!(red, "pen 2's line is red");
    }

    #[test]
    fn a_drawing_off_the_hard_clip_is_refused() {
        let profile = &hp7475a();
        let mut sheet = square_sheet();
        sheet.layers[0].lines.push(Polyline::open(vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 1.0),
        ]));
        assert!(matches!(
            simulate_sheet(&sheet, profile, &JobOptions::default()),
            Err(DeviceError::OutsideClip(_))
        ));
    }
}

//! Deck language 2 run: the frames of `animate` blocks against what
//! DECKS.md says they are, written out as 1974 cards (each share computed
//! here from the page's formulas), and against the 1974 `repeat` decks
//! they replace.

use std::fmt::Write as _;

use glam::DVec3;
use ovoid::deck::{MemoryLoader, parse_str};
use ovoid::script::{Frame, frame_count, frames};
use proptest::prelude::*;

use crate::util::{assert_mentions, ovoid, repo, text};

/// A small figure: three ellipsoids in a chain, grounded, in front of the
/// eye, and a first view (lines 1 to 8).
const FIG: &str = "\
ellipsoid a 2 3 1.5
ellipsoid b 1 4 1
ellipsoid c 1.5 1 2.5
joint ab a 0 -3 0 b 0 4 0
joint bc b 0 -4 0 c 0 1 0.5
ground
shift 0 0 40
view 0 3 40
";

/// Every frame of `cards` after the figure.
fn run(cards: &str) -> Vec<Frame> {
    let deck = parse_str(&format!("{FIG}{cards}"), "t.deck", &MemoryLoader::new())
        .unwrap_or_else(|e| panic!("the deck parses: {e}\n{cards}"));
    let frames: Vec<Frame> = frames(&deck)
        .unwrap_or_else(|e| panic!("the deck runs: {e}"))
        .map(|f| f.unwrap_or_else(|e| panic!("a frame fails: {e}")))
        .collect();
    assert_eq!(frames.len() as u64, frame_count(&deck), "frame_count");
    frames
}

/// The largest difference between two numbers, relative to `scale`.
fn close(a: f64, b: f64, scale: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * scale.max(a.abs()).max(b.abs())
}

/// Asserts that two runs pose alike, frame numbers too, to `tol`
/// relative (0: bit for bit).
fn same_poses(got: &[Frame], want: &[Frame], tol: f64) {
    assert_eq!(got.len(), want.len(), "frame counts");
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.index, w.index);
        same_pose(g, w, tol);
    }
}

/// Asserts that two frames pose alike (view, ellipsoids, colours).
fn same_pose(g: &Frame, w: &Frame, tol: f64) {
    {
        for k in 0..3 {
            assert!(
                close(g.view[k], w.view[k], 1.0, tol),
                "frame {} view {} != {}",
                g.index,
                g.view,
                w.view
            );
        }
        for (ge, we) in g.ellipsoids.iter().zip(&w.ellipsoids) {
            let pairs = ge
                .centre
                .to_array()
                .into_iter()
                .zip(we.centre.to_array())
                .chain(ge.axes.to_array().into_iter().zip(we.axes.to_array()))
                .chain(
                    ge.rotation
                        .to_cols_array()
                        .into_iter()
                        .zip(we.rotation.to_cols_array()),
                );
            for (x, y) in pairs {
                assert!(
                    close(x, y, 1.0, tol),
                    "frame {} ellipsoid {}: {x} != {y}\n{ge:?}\n{we:?}",
                    g.index,
                    ge.name
                );
            }
        }
        for i in 0..g.ellipsoids.len() {
            assert_eq!(g.colour(i), w.colour(i), "frame {} colour", g.index);
        }
    }
}

/// The angle (degrees) of the rotation taking `from` to `to`.
fn turned(from: glam::DMat3, to: glam::DMat3) -> f64 {
    let rel = to * from.transpose();
    let c = ((rel.x_axis.x + rel.y_axis.y + rel.z_axis.z - 1.0) / 2.0).clamp(-1.0, 1.0);
    c.acos().to_degrees()
}

#[test]
fn a_bend_over_any_range_ends_its_whole_angle_from_the_start() {
    let start = run("draw\n").remove(0);
    for pace in ["linear", "accelerate", "decelerate", "smooth"] {
        for (a, b, n) in [(1, 1, 1), (1, 12, 12), (5, 12, 20), (3, 99, 100), (2, 8, 8)] {
            let frames = run(&format!(
                "animate {n}\n  {pace} {a} {b} bend bc b 30 x\nend\n"
            ));
            let last = frames.last().expect("frames");
            let angle = turned(start.ellipsoids[2].rotation, last.ellipsoids[2].rotation);
            assert!(
                ((angle - 30.0) / 30.0).abs() < 1e-12,
                "{pace} {a}-{b}: turned {angle}"
            );
            // And the pose is the single 1974 bend's.
            same_pose(last, &run("bend bc b 30 x\ndraw\n")[0], 1e-12);
        }
    }
}

#[test]
fn a_grow_over_a_range_multiplies_by_its_whole_factor() {
    for pace in ["linear", "accelerate", "decelerate", "smooth"] {
        let frames = run(&format!("animate 9\n  {pace} 2 9 grow 2.5\nend\n"));
        same_pose(&frames[8], &run("grow 2.5\ndraw\n")[0], 1e-12);
    }
}

#[test]
fn a_linear_range_poses_as_the_1974_repeat_with_a_1_over_n_step() {
    // Steps that are exact in binary: bit for bit.
    let paced = run("animate 12
  linear 1 12 bend ab a 30 z
  linear 1 12 shift 0 0 12
  linear 1 12 rotate 60 y b
  linear 1 12 rotate -6 x 0 2 40
end
");
    let repeat = run("repeat 12
  bend ab a 2.5 z
  shift 0 0 1
  rotate 5 y b
  rotate -0.5 x 0 2 40
  draw
end
");
    same_poses(&paced, &repeat, 0.0);
    // A grow's share is F^(1/n), which powf gives to rounding only.
    let paced = run("animate 12\n  linear 1 12 grow 4096\n  linear 1 12 bend ab a 30 z\nend\n");
    let repeat = run("repeat 12\n  grow 2\n  bend ab a 2.5 z\n  draw\nend\n");
    same_poses(&paced, &repeat, 1e-12);
    // Steps that are not exact (10/7): the same to rounding.
    let paced = run("animate 7\n  linear 1 7 bend bc b 10 x\n  linear 1 7 shift 1 0 0\nend\n");
    let step = 10.0 / 7.0;
    let repeat = run(&format!(
        "repeat 7\n  bend bc b {step:?} x\n  shift {:?} 0 0\n  draw\nend\n",
        1.0 / 7.0
    ));
    same_poses(&paced, &repeat, 1e-12);
}

#[test]
fn the_shares_of_each_pace_are_the_pages() {
    // shift 0 0 T over n frames moves by the pace's weight each frame.
    let n = 5;
    for (pace, weights, total) in [
        ("accelerate", [1.0, 2.0, 3.0, 4.0, 5.0], 15.0),
        ("decelerate", [5.0, 4.0, 3.0, 2.0, 1.0], 15.0),
        ("smooth", [1.0, 2.0, 3.0, 2.0, 1.0], 9.0),
        ("linear", [1.0; 5], 5.0),
        ("every", [1.0; 5], 1.0),
    ] {
        let frames = run(&format!(
            "animate {n}\n  {pace} 1 {n} shift {total} 0 0\nend\n"
        ));
        let mut x = 0.0;
        for (f, w) in frames.iter().zip(weights) {
            x += w;
            assert!(
                (f.ellipsoids[0].centre.x - x).abs() < 1e-12,
                "{pace}: frame {} at {} not {x}",
                f.index,
                f.ellipsoids[0].centre.x
            );
        }
    }
}

#[test]
fn view_moves_its_window_toward_the_target() {
    // From (0, 3, 40) to (8, -5, 60) over 4 decelerating frames: weights
    // 4 3 2 1, so the fraction of the way left is 4/10, 3/6, 2/3, 1.
    let frames = run("animate 4\n  decelerate 1 4 view 8 -5 60\nend\n");
    let target = DVec3::new(8.0, -5.0, 60.0);
    let mut d = DVec3::new(0.0, 3.0, 40.0);
    for (f, frac) in frames.iter().zip([0.4, 0.5, 2.0 / 3.0, 1.0]) {
        d += frac * (target - d);
        assert!((f.view - d).length() < 1e-12, "{} != {d}", f.view);
    }
    assert_eq!(frames[3].view, target, "exactly at the target on frame B");
    // linear moves evenly.
    let frames = run("animate 4\n  linear 1 4 view 8 -5 60\nend\n");
    let xs: Vec<f64> = frames.iter().map(|f| f.view.x).collect();
    assert_eq!(xs, [2.0, 4.0, 6.0, 8.0]);
    // Outside its range the window stays.
    let frames = run("animate 6\n  at 3 view 1 2 50\nend\n");
    let zs: Vec<f64> = frames.iter().map(|f| f.view.z).collect();
    assert_eq!(zs, [40.0, 40.0, 50.0, 50.0, 50.0, 50.0]);
}

#[test]
fn ground_and_colour_act_whole_at_every_frame_of_their_range() {
    let frames = run("animate 4
  linear 1 4 shift 0 2 0
  smooth 2 3 ground
  at 3 colour b 200 40 40
end
");
    let lowest = |f: &Frame| {
        f.ellipsoids
            .iter()
            .map(|e| {
                let r = e.rotation;
                let col = DVec3::new(
                    r.col(1).x * e.axes.x,
                    r.col(1).y * e.axes.y,
                    r.col(1).z * e.axes.z,
                );
                e.centre.y - col.length()
            })
            .fold(f64::INFINITY, f64::min)
    };
    // Frame 1 lifted by 0.5, frames 2 and 3 grounded, frame 4 lifted 0.5 again.
    let lows: Vec<f64> = frames.iter().map(lowest).collect();
    for (got, want) in lows.iter().zip([0.5, 0.0, 0.0, 0.5]) {
        assert!((got - want).abs() < 1e-12, "{lows:?}");
    }
    let colours: Vec<String> = frames.iter().map(|f| f.colour(1).to_string()).collect();
    assert_eq!(colours, ["#000000", "#000000", "#c82828", "#c82828"]);
}

#[test]
fn cards_act_in_written_order_within_a_frame_and_a_call_where_it_stands() {
    // The rotation about a fixed point and the shift do not commute.
    let paced = run("sequence lift 2
  linear 1 2 shift 0 4 0
  at 2 rotate 90 z 0 0 40
end
animate 3
  linear 1 3 rotate 30 z 0 0 40
  call 2 lift
  every 1 3 shift 1 0 0
end
");
    let explicit = run("rotate 10 z 0 0 40
shift 1 0 0
draw
rotate 10 z 0 0 40
shift 0 2 0
shift 1 0 0
draw
rotate 10 z 0 0 40
shift 0 2 0
rotate 90 z 0 0 40
shift 1 0 0
draw
");
    same_poses(&paced, &explicit, 1e-12);
}

#[test]
fn rotate_about_an_ellipsoid_turns_about_its_centre_at_that_moment() {
    let paced = run("animate 2\n  linear 1 2 shift 10 0 0\n  linear 1 2 rotate 90 z c\nend\n");
    let explicit = run("shift 5 0 0\nrotate 45 z c\ndraw\nshift 5 0 0\nrotate 45 z c\ndraw\n");
    same_poses(&paced, &explicit, 1e-12);
}

#[test]
fn variables_stand_for_their_numbers() {
    let with = run("set knee 30
set half 15
set n 6
repeat $n
  bend bc b -$half x
end
animate $n
  linear 1 $n bend bc b $knee x
  at $n colour 3 $n 0 0
end
");
    let without = run("repeat 6
  bend bc b -15 x
end
animate 6
  linear 1 6 bend bc b 30 x
  at 6 colour 3 6 0 0
end
");
    same_poses(&with, &without, 0.0);
    // `set` may stand before the figure cards, and be set again.
    let deck = parse_str(
        "set w 2\nellipsoid a $w 1 1\nset w 3\nellipsoid b $w 1 1\njoint j a 0 -1 0 b 0 1 0\n",
        "t.deck",
        &MemoryLoader::new(),
    )
    .expect("parses");
    assert_eq!(deck.ellipsoids[0].axes.x, 2.0);
    assert_eq!(deck.ellipsoids[1].axes.x, 3.0);
}

#[test]
fn frames_are_numbered_through_the_whole_deck() {
    let deck_text =
        format!("{FIG}draw\nanimate 3\n  linear 1 3 shift 0 0 3\nend\nrepeat 2\n  draw\nend\n");
    let deck = parse_str(&deck_text, "t.deck", &MemoryLoader::new()).expect("parses");
    assert_eq!(frame_count(&deck), 6);
    let all: Vec<Frame> = frames(&deck)
        .expect("runs")
        .map(|f| f.expect("frame"))
        .collect();
    let lines: Vec<(usize, u32)> = all.iter().map(|f| (f.index, f.card.line)).collect();
    assert_eq!(lines, [(1, 9), (2, 10), (3, 10), (4, 10), (5, 14), (6, 14)]);
    // A window of frames, with earlier frames run but not copied.
    let some: Vec<Frame> = frames(&deck)
        .expect("runs")
        .within(3, 5)
        .map(|f| f.expect("frame"))
        .collect();
    assert_eq!(some, all[2..5].to_vec());
    let mut script = frames(&deck).expect("runs");
    let skipped: Vec<usize> = std::iter::from_fn(|| script.skip_frame())
        .map(|r| r.expect("frame"))
        .collect();
    assert_eq!(skipped, [1, 2, 3, 4, 5, 6]);
}

#[test]
fn an_animate_block_needs_a_view_by_its_first_frame() {
    let fig = FIG.replace("view 0 3 40\n", "");
    let deck = parse_str(
        &format!("{fig}animate 3\n  at 2 view 0 3 40\nend\n"),
        "t.deck",
        &MemoryLoader::new(),
    )
    .expect("parses");
    let err = frames(&deck).expect_err("no view at frame 1");
    assert_eq!(
        err.to_string(),
        "t.deck:8:1: error: the first frame of this `animate` block is drawn before any `view` card: \
         expected a `view X Y Z` card before the block, or a paced `view` acting at its frame 1"
    );
    // A view acting at frame 1 sets the window before that frame is drawn.
    let deck = parse_str(
        &format!("{fig}animate 3\n  linear 1 3 view 0 3 40\nend\n"),
        "t.deck",
        &MemoryLoader::new(),
    )
    .expect("parses");
    let views: Vec<DVec3> = frames(&deck)
        .expect("runs")
        .map(|f| f.expect("frame").view)
        .collect();
    assert_eq!(views, vec![DVec3::new(0.0, 3.0, 40.0); 3]);
}

#[test]
fn render_dump_and_check_see_animate_frames() {
    let dir = std::env::temp_dir().join(format!("ovoid-animate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let deck = dir.join("a.deck");
    std::fs::write(
        &deck,
        format!(
            "{FIG}draw\nsequence nod 2\n  smooth 1 2 bend ab a 10 x\nend\nanimate 4\n  call 1 nod\n  call 3 nod\n  at 4 colour c 0 0 255\nend\ndraw\n"
        ),
    )
    .expect("write deck");
    let deck_arg = deck.to_str().expect("utf-8 path");
    let o = ovoid(&[
        "render", deck_arg, "--frames", "2-5", "--format", "json", "-o", "-",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let dump: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let got: Vec<(u64, String, String)> = dump["frames"]
        .as_array()
        .expect("frames")
        .iter()
        .map(|f| {
            (
                f["index"].as_u64().expect("index"),
                f["card"]
                    .as_str()
                    .expect("card")
                    .rsplit(':')
                    .next()
                    .expect("line")
                    .to_string(),
                f["ellipsoids"][2]["colour"]
                    .as_str()
                    .expect("colour")
                    .to_string(),
            )
        })
        .collect();
    let want: Vec<(u64, String, String)> = [
        (2, "13", "#000000"),
        (3, "13", "#000000"),
        (4, "13", "#000000"),
        (5, "13", "#0000ff"),
    ]
    .iter()
    .map(|&(i, l, c)| (i, l.to_string(), c.to_string()))
    .collect();
    assert_eq!(got, want);
    let o = ovoid(&["check", deck_arg]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert_mentions(
        &out,
        &[
            "frames: 6\n",
            &format!("  animate {deck_arg}:13: frames 2-5; calls nod (2 times)\n"),
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paces as written, and `at`.
const PACES: [&str; 6] = [
    "linear",
    "accelerate",
    "decelerate",
    "smooth",
    "every",
    "at",
];

/// One random paced card of a block of `n` frames: its pace (index into
/// [`PACES`]), range and action (kind, and three numbers).
#[derive(Debug, Clone)]
struct Card {
    pace: usize,
    first: u64,
    last: u64,
    kind: u32,
    v: [f64; 3],
}

fn card(n: u64) -> impl Strategy<Value = Card> {
    (
        0..6usize,
        1..=n,
        1..=n,
        0..8u32,
        prop::array::uniform3(-1.0f64..1.0),
    )
        .prop_map(|(pace, a, b, kind, v)| {
            let (first, last) = if pace == 5 {
                (a, a)
            } else {
                (a.min(b), a.max(b))
            };
            Card {
                pace,
                first,
                last,
                kind,
                v,
            }
        })
}

impl Card {
    /// The card as written in a block.
    fn written(&self) -> String {
        let range = if self.pace == 5 {
            format!("at {}", self.first)
        } else {
            format!("{} {} {}", PACES[self.pace], self.first, self.last)
        };
        format!("{range} {}", self.action(1.0, None))
    }

    /// The action with share `s` (`grow_s`: the exponent of a grow's factor).
    fn action(&self, s: f64, view: Option<DVec3>) -> String {
        let [x, y, z] = self.v;
        match self.kind {
            0 => format!(
                "shift {:?} {:?} {:?}",
                s * 4.0 * x,
                s * 4.0 * y,
                s * 4.0 * z
            ),
            1 => format!("bend bc b {:?} x", s * 60.0 * x),
            2 => format!("bend ab b {:?} z", s * 60.0 * y),
            3 => format!("rotate {:?} y c", s * 90.0 * z),
            4 => format!("rotate {:?} z 1 2 40", s * 90.0 * x),
            5 => format!("grow {:?}", 1.5f64.powf(x).powf(s)),
            6 => match view {
                Some(d) => format!("view {:?} {:?} {:?}", d.x, d.y, d.z),
                None => format!("view {:?} {:?} {:?}", 5.0 * x, 5.0 * y, 40.0 + 10.0 * z),
            },
            _ => format!(
                "colour {} {} 0 0",
                1 + (x.abs() * 2.99) as u32,
                (y.abs() * 255.0) as u32
            ),
        }
    }

    fn target(&self) -> DVec3 {
        let [x, y, z] = self.v;
        DVec3::new(5.0 * x, 5.0 * y, 40.0 + 10.0 * z)
    }
}

/// The weight of frame `k` of `n` as DECKS.md gives it.
fn weight(pace: usize, k: u64, n: u64) -> f64 {
    (match pace {
        1 => k,
        2 => n + 1 - k,
        3 => k.min(n + 1 - k),
        _ => 1,
    }) as f64
}

/// The language-2 block written out as 1974 cards: for every frame, the
/// share of every card whose range holds it, in order, then `draw`.
fn expand(n: u64, cards: &[Card]) -> String {
    let mut out = String::new();
    let mut view = DVec3::new(0.0, 3.0, 40.0);
    for f in 1..=n {
        for c in cards {
            if f < c.first || f > c.last {
                continue;
            }
            let len = c.last - c.first + 1;
            let k = f - c.first + 1;
            let ws: Vec<f64> = (1..=len).map(|j| weight(c.pace, j, len)).collect();
            let total: f64 = ws.iter().sum();
            let s = if c.pace == 4 {
                1.0
            } else {
                ws[k as usize - 1] / total
            };
            if c.kind == 6 {
                let left: f64 = ws[k as usize - 1..].iter().sum();
                view += (ws[k as usize - 1] / left) * (c.target() - view);
                if k == len {
                    view = c.target();
                }
                let _ = writeln!(out, "{}", c.action(s, Some(view)));
            } else {
                let _ = writeln!(out, "{}", c.action(s, None));
            }
        }
        out.push_str("draw\n");
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random paced blocks pose as their frames written out card by card.
    #[test]
    fn random_paced_blocks_pose_as_their_shares_written_out(
        (n, cards) in (1..=16u64).prop_flat_map(|n| (Just(n), prop::collection::vec(card(n), 1..8)))
    ) {
        let mut block = format!("animate {n}\n");
        for c in &cards {
            let _ = writeln!(block, "  {}", c.written());
        }
        block.push_str("end\n");
        let paced = run(&block);
        let explicit = run(&expand(n, &cards));
        same_poses(&paced, &explicit, 1e-9);
    }

    /// A sequence called at random frames poses as its cards written in
    /// the block at the call's place, their ranges moved.
    #[test]
    fn a_call_is_its_sequences_cards_moved_to_the_call(
        (m, seq, at) in (1..=6u64).prop_flat_map(|m| (Just(m), prop::collection::vec(card(m), 1..5), 1..=7u64))
    ) {
        let n = at + m - 1;
        let mut with_call = format!("sequence s {m}\n");
        for c in &seq {
            let _ = writeln!(with_call, "  {}", c.written());
        }
        let _ = writeln!(with_call, "end\nanimate {n}\n  every 1 {n} shift 0.1 0 0\n  call {at} s\nend");
        let mut moved = vec![Card { pace: 4, first: 1, last: n, kind: 0, v: [0.025, 0.0, 0.0] }];
        moved.extend(seq.iter().map(|c| Card { first: c.first + at - 1, last: c.last + at - 1, ..c.clone() }));
        same_poses(&run(&with_call), &run(&expand(n, &moved)), 1e-9);
    }
}

#[test]
fn the_bundled_language_2_decks_check() {
    for name in ["walk2.deck", "throw.deck"] {
        let path = repo().join("decks").join(name);
        let o = ovoid(&["check", path.to_str().expect("utf-8 path")]);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
    }
}

#[test]
fn the_walk_as_sequences_poses_as_the_1974_walk() {
    let run_file = |name: &str| -> Vec<Frame> {
        let deck = ovoid::deck::parse_file(&repo().join("decks").join(name)).expect("parses");
        frames(&deck)
            .expect("runs")
            .map(|f| f.expect("frame"))
            .collect()
    };
    let walk = run_file("walk.deck");
    let walk2 = run_file("walk2.deck");
    assert_eq!(walk.len(), 48);
    // Turning the scene back and forth is not exact in binary: the same
    // poses to rounding.
    same_poses(&walk2, &walk, 1e-9);
}

#[test]
fn a_parsed_block_holds_its_calls_expanded_where_they_stand() {
    use ovoid::deck::{Action, Pace};
    let deck = parse_str(
        &format!(
            "{FIG}sequence s 3\n  smooth 2 3 shift 1 0 0\n  at 1 ground\nend\nanimate 10\n  linear 1 10 grow 2\n  call 5 s\n  every 4 4 ground\nend\n"
        ),
        "t.deck",
        &MemoryLoader::new(),
    )
    .expect("parses");
    let Some(Action::Animate(block)) = deck.actions.last().map(|c| &c.action) else {
        panic!("the last card is the animate block: {:?}", deck.actions);
    };
    assert_eq!(block.frames, 10);
    let cards: Vec<(Pace, u64, u64, u32)> = block
        .cards
        .iter()
        .map(|c| (c.pace, c.first, c.last, c.span.line))
        .collect();
    // The sequence's cards at the call's place, moved by 4 frames, each at
    // its own line in the sequence.
    assert_eq!(
        cards,
        [
            (Pace::Linear, 1, 10, 14),
            (Pace::Smooth, 6, 7, 10),
            (Pace::Linear, 5, 5, 11),
            (Pace::Every, 4, 4, 16),
        ]
    );
    let calls: Vec<(&str, u64, u64, u32)> = block
        .calls
        .iter()
        .map(|c| (c.name.as_str(), c.at, c.frames, c.span.line))
        .collect();
    assert_eq!(calls, [("s", 5, 3, 15)]);
}

#[test]
fn check_counts_an_animate_block_inside_a_repeat() {
    let dir = tempfile::tempdir().expect("temp dir");
    let deck = dir.path().join("r.deck");
    std::fs::write(
        &deck,
        format!(
            "{FIG}draw\nrepeat 3\n  animate 2\n    linear 1 2 shift 1 0 0\n  end\n  draw\nend\n"
        ),
    )
    .expect("write deck");
    let deck_arg = deck.to_str().expect("utf-8 path");
    let o = ovoid(&["check", deck_arg]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // 1 + 3 × (2 + 1) frames; the block's first run makes frames 2 and 3.
    assert_mentions(
        &text(&o.stdout),
        &[
            "frames: 10\n",
            &format!("  animate {deck_arg}:11: frames 2-3, then 2 more times\n"),
        ],
    );
}

//! Running a deck's actions: frames copied out versus frames stepped over;
//! and posing a 1000-frame `animate` block of the human figure with 40
//! overlapping paced cards against the bare 1974 `repeat` deck of the same
//! motion (benches/README.md).

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use ovoid::deck::{
    Action, ActionCard, Axis, Deck, EllipsoidCard, JointCard, MemoryLoader, RotateCentre, Span,
    parse_str,
};
use ovoid::script::{frame_count, frames};

/// A 16-ellipsoid figure (a binary tree of joints) and 1000 frames, each
/// after a bend, a rotation about an ellipsoid and a shift.
fn deck() -> Deck {
    let span = Span {
        file: Arc::from("bench.deck"),
        line: 1,
        col: 1,
    };
    let n = 16;
    let ellipsoids = (0..n)
        .map(|i| EllipsoidCard {
            name: format!("e{i}"),
            axes: DVec3::new(0.3, 1.0, 0.4),
            span: span.clone(),
        })
        .collect();
    let joints = (1..n)
        .map(|i| JointCard {
            name: format!("j{i}"),
            ellipsoids: [(i - 1) / 2, i],
            offsets: [DVec3::new(0.1, -1.0, 0.0), DVec3::new(0.0, 1.0, 0.0)],
            span: span.clone(),
        })
        .collect();
    let card = |action| ActionCard {
        action,
        span: span.clone(),
    };
    let body = vec![
        card(Action::Bend {
            joint: 2,
            ellipsoid: 1,
            angle: 5.0,
            axis: Axis::X,
        }),
        card(Action::Rotate {
            angle: 3.0,
            axis: Axis::Y,
            centre: RotateCentre::Ellipsoid(0),
        }),
        card(Action::Shift(DVec3::new(0.01, 0.0, 0.0))),
        card(Action::Draw),
    ];
    Deck {
        ellipsoids,
        joints,
        actions: vec![
            card(Action::View(DVec3::new(0.0, 2.0, 30.0))),
            card(Action::Repeat { count: 1000, body }),
        ],
    }
}

fn bench(c: &mut Criterion) {
    let d = deck();
    let mut group = c.benchmark_group("script_1000_frames");
    group.bench_function("collect_frames", |b| {
        b.iter(|| {
            let frames: Vec<_> = frames(black_box(&d)).unwrap().map(Result::unwrap).collect();
            black_box(frames.len())
        })
    });
    group.bench_function("skip_frames", |b| {
        b.iter(|| {
            let mut s = frames(black_box(&d)).unwrap();
            let mut last = 0;
            while let Some(i) = s.skip_frame() {
                last = i.unwrap();
            }
            black_box(last)
        })
    });
    group.finish();
}

/// The joints of `decks/figures/human.deck` with the ellipsoid on the side
/// that stays still.
const JOINTS: [(&str, &str); 12] = [
    ("l_hip", "pelvis"),
    ("l_knee", "l_thigh"),
    ("l_ankle", "l_shin"),
    ("r_hip", "pelvis"),
    ("r_knee", "r_thigh"),
    ("r_ankle", "r_shin"),
    ("l_shoulder", "chest"),
    ("l_elbow", "l_upper_arm"),
    ("r_shoulder", "chest"),
    ("r_elbow", "r_upper_arm"),
    ("waist", "pelvis"),
    ("skull", "neck"),
];

/// The 40 paced cards: (pace, first block, last block, action with its
/// whole amount). Their ranges are whole blocks of 100 frames, so that the
/// 1974 deck can do the same motion a block at a time.
fn paced_cards() -> Vec<(&'static str, u64, u64, String)> {
    let paces = ["linear", "accelerate", "decelerate", "smooth"];
    (0..40u64)
        .map(|i| {
            // Blocks a..b: a in 0..5, b in 5..=10, so that about half the
            // cards act in every frame.
            let a = (i * 7) % 5;
            let b = 5 + (i * 7) % 6;
            let (j, e) = JOINTS[i as usize % JOINTS.len()];
            let angle = 5.0 + (i % 9) as f64;
            let action = match i % 10 {
                8 => format!("rotate {angle} y pelvis"),
                9 => "shift 30 0 0".to_string(),
                _ => format!("bend {j} {e} {angle} {}", ["x", "z"][i as usize % 2]),
            };
            (paces[i as usize % 4], a, b, action)
        })
        .collect()
}

const STAGE: &str = "include \"human.deck\"\nground\nshift 0 0 1500\nview 0 100 1500\n";

/// The language-2 deck: one `animate 1000` block of the 40 cards.
fn animate_deck() -> String {
    let mut out = format!("{STAGE}animate 1000\n");
    for (pace, a, b, action) in paced_cards() {
        out.push_str(&format!("  {pace} {} {} {action}\n", a * 100 + 1, b * 100));
    }
    out.push_str("end\n");
    out
}

/// The bare 1974 deck of the same motion: for each block of 100 frames a
/// `repeat 100` of every card active in it, at its linear step, then
/// `draw` (the same cards act in every frame as in the paced deck; the
/// paced deck spreads some of them unevenly).
fn repeat_deck() -> String {
    let cards = paced_cards();
    let mut out = STAGE.to_string();
    for block in 0..10 {
        out.push_str("repeat 100\n");
        for (_, a, b, action) in &cards {
            if (*a..*b).contains(&block) {
                let frames = (b - a) as f64 * 100.0;
                let mut words: Vec<String> = action.split(' ').map(str::to_string).collect();
                // The amount is the first number of shift, the third word
                // of rotate and the fourth of bend.
                let at = match words[0].as_str() {
                    "shift" => 1,
                    "rotate" => 1,
                    _ => 3,
                };
                let whole: f64 = words[at].parse().expect("a number");
                words[at] = format!("{:?}", whole / frames);
                out.push_str(&format!("  {}\n", words.join(" ")));
            }
        }
        out.push_str("  draw\nend\n");
    }
    out
}

fn parse(text: &str) -> Deck {
    let human = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/decks/figures/human.deck"
    ))
    .expect("the human figure");
    let loader = MemoryLoader::new().with("human.deck", human);
    parse_str(text, "bench.deck", &loader).expect("the bench deck parses")
}

fn pose_all(d: &Deck) -> usize {
    let mut s = frames(d).unwrap();
    let mut last = 0;
    while let Some(i) = s.skip_frame() {
        last = i.unwrap();
    }
    last
}

fn bench_animate(c: &mut Criterion) {
    let paced = parse(&animate_deck());
    let repeat = parse(&repeat_deck());
    assert_eq!(frame_count(&paced), 1000);
    assert_eq!(frame_count(&repeat), 1000);
    let mut group = c.benchmark_group("animate_1000_frames_40_cards");
    group.bench_function("repeat_1974", |b| {
        b.iter(|| black_box(pose_all(black_box(&repeat))))
    });
    group.bench_function("animate", |b| {
        b.iter(|| black_box(pose_all(black_box(&paced))))
    });
    group.finish();
}

criterion_group!(benches, bench, bench_animate);
criterion_main!(benches);

//! Decks that parse: each compared with the `Deck` written out by hand.

use std::sync::Arc;

use glam::DVec3;
use ovoid::deck::{
    Action, ActionCard, Axis, Deck, EllipsoidCard, JointCard, MemoryLoader, RotateCentre, Span,
    parse_file, parse_str,
};

fn span(file: &str, line: u32, col: u32) -> Span {
    Span {
        file: Arc::from(file),
        line,
        col,
    }
}

fn card(action: Action, file: &str, line: u32, col: u32) -> ActionCard {
    ActionCard {
        action,
        span: span(file, line, col),
    }
}

fn parse(text: &str) -> Deck {
    match parse_str(text, "t.deck", &MemoryLoader::new()) {
        Ok(deck) => deck,
        Err(e) => panic!("deck should parse, got:\n{e}"),
    }
}

const LEG: &str = "\
# a leg
ellipsoid thigh 1 4 1
ellipsoid shin  0.8,3.5,0.8
joint knee thigh 0 -4 0  shin 0 3.5 0
view 0 0 20
draw
";

fn leg_figure(file: &str, first_line: u32) -> (Vec<EllipsoidCard>, Vec<JointCard>) {
    let e = vec![
        EllipsoidCard {
            name: "thigh".into(),
            axes: DVec3::new(1.0, 4.0, 1.0),
            span: span(file, first_line, 1),
        },
        EllipsoidCard {
            name: "shin".into(),
            axes: DVec3::new(0.8, 3.5, 0.8),
            span: span(file, first_line + 1, 1),
        },
    ];
    let j = vec![JointCard {
        name: "knee".into(),
        ellipsoids: [0, 1],
        offsets: [DVec3::new(0.0, -4.0, 0.0), DVec3::new(0.0, 3.5, 0.0)],
        span: span(file, first_line + 2, 1),
    }];
    (e, j)
}

/// The `rotate` action by `angle` degrees about `axis` through `centre`.
fn rotate(angle: f64, axis: Axis, centre: RotateCentre) -> Action {
    Action::Rotate {
        angle,
        axis,
        centre,
    }
}

#[test]
fn a_small_deck_parses_to_exactly_the_expected_deck() {
    let (ellipsoids, joints) = leg_figure("t.deck", 2);
    let expected = Deck {
        ellipsoids,
        joints,
        actions: vec![
            card(Action::View(DVec3::new(0.0, 0.0, 20.0)), "t.deck", 5, 1),
            card(Action::Draw, "t.deck", 6, 1),
        ],
    };
    assert_eq!(parse(LEG), expected);
}

#[test]
fn every_action_card() {
    let text = "\
ellipsoid a 1 1 1
ellipsoid b 2 2 2
joint j a 0 1 0 b 0 -2 0
view 1 2 30
shift 1 -2 3.5
rotate 90 x 1 2 3
rotate -45 Y b
rotate 10 3 1
ground
grow 1.5
bend j a 30 z
bend 1 2 -1e1 2
draw
";
    let d = parse(text);
    let got: Vec<Action> = d.actions.into_iter().map(|c| c.action).collect();
    let expected = vec![
        Action::View(DVec3::new(1.0, 2.0, 30.0)),
        Action::Shift(DVec3::new(1.0, -2.0, 3.5)),
        rotate(
            90.0,
            Axis::X,
            RotateCentre::Point(DVec3::new(1.0, 2.0, 3.0)),
        ),
        rotate(-45.0, Axis::Y, RotateCentre::Ellipsoid(1)),
        rotate(10.0, Axis::Z, RotateCentre::Ellipsoid(0)),
        Action::Ground,
        Action::Grow(1.5),
        Action::Bend {
            joint: 0,
            ellipsoid: 0,
            angle: 30.0,
            axis: Axis::Z,
        },
        Action::Bend {
            joint: 0,
            ellipsoid: 1,
            angle: -10.0,
            axis: Axis::Y,
        },
        Action::Draw,
    ];
    assert_eq!(got, expected);
}

#[test]
fn rotate_forms_are_told_apart_by_argument_count() {
    let text = "ellipsoid a 1 1 1\nellipsoid b 1 1 1\njoint j a 0 0 0 b 0 0 0\nrotate 30 y 2\nrotate 30 y 0 0 0\n";
    let d = parse(text);
    assert_eq!(
        d.actions[0].action,
        rotate(30.0, Axis::Y, RotateCentre::Ellipsoid(1))
    );
    assert_eq!(
        d.actions[1].action,
        rotate(30.0, Axis::Y, RotateCentre::Point(DVec3::ZERO))
    );
}

#[test]
fn keywords_and_axes_are_case_insensitive_names_are_not() {
    let text = "ELLIPSOID Arm 1 1 1\nEllipsoid arm 2 2 2\nJoInT elbow Arm 0 0 0 arm 0 0 0\nVIEW 0 0 5\nRotate 5 X arm\nDRAW\n";
    let d = parse(text);
    assert_eq!(d.ellipsoids[0].name, "Arm");
    assert_eq!(d.ellipsoids[1].name, "arm");
    assert_eq!(d.joints[0].ellipsoids, [0, 1]);
    assert_eq!(
        d.actions[1].action,
        rotate(5.0, Axis::X, RotateCentre::Ellipsoid(1))
    );
    assert_eq!(d.actions[2].action, Action::Draw);
}

#[test]
fn commas_comments_blank_lines_and_tabs() {
    let text = "\n  # heading comment\n\tellipsoid  e\t1,2, 3 # semi-axes\n\n,shift 1,2,3,\ndraw# no space before the comment\n";
    let d = parse(text);
    assert_eq!(d.ellipsoids[0].axes, DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(d.ellipsoids[0].span, span("t.deck", 3, 2));
    // the leading comma is ignored: the card starts at column 2
    assert_eq!(
        d.actions[0],
        card(Action::Shift(DVec3::new(1.0, 2.0, 3.0)), "t.deck", 5, 2)
    );
    assert_eq!(d.actions[1], card(Action::Draw, "t.deck", 6, 1));
}

#[test]
fn numbers_refer_by_position_in_definition_order() {
    let text = "\
ellipsoid head 1 1 1
ellipsoid neck 1 1 1
ellipsoid body 1 1 1
joint j1 1 0 0 0 2 0 0 0
joint j2 neck 0 0 0 3 0 0 0
bend 2 3 10 x
bend j1 1 10 1
";
    let d = parse(text);
    assert_eq!(d.joints[0].ellipsoids, [0, 1]);
    assert_eq!(d.joints[1].ellipsoids, [1, 2]);
    assert_eq!(
        d.actions[0].action,
        Action::Bend {
            joint: 1,
            ellipsoid: 2,
            angle: 10.0,
            axis: Axis::X
        }
    );
    assert_eq!(
        d.actions[1].action,
        Action::Bend {
            joint: 0,
            ellipsoid: 0,
            angle: 10.0,
            axis: Axis::X
        }
    );
}

#[test]
fn nested_repeats() {
    let text = "\
ellipsoid e 1 1 1
view 0 0 10
repeat 3
  shift 1 0 0
  REPEAT 2
    rotate 10 y e
    draw
  end
  repeat 0
  END
end
draw
";
    let f = "t.deck";
    let inner = card(
        Action::Repeat {
            count: 2,
            body: vec![
                card(rotate(10.0, Axis::Y, RotateCentre::Ellipsoid(0)), f, 6, 5),
                card(Action::Draw, f, 7, 5),
            ],
        },
        f,
        5,
        3,
    );
    let empty = card(
        Action::Repeat {
            count: 0,
            body: vec![],
        },
        f,
        9,
        3,
    );
    let outer = card(
        Action::Repeat {
            count: 3,
            body: vec![
                card(Action::Shift(DVec3::new(1.0, 0.0, 0.0)), f, 4, 3),
                inner,
                empty,
            ],
        },
        f,
        3,
        1,
    );
    let d = parse(text);
    assert_eq!(
        d.actions,
        vec![
            card(Action::View(DVec3::new(0.0, 0.0, 10.0)), f, 2, 1),
            outer,
            card(Action::Draw, f, 12, 1),
        ]
    );
}

#[test]
fn repeat_counts() {
    let d = parse("repeat 1e3\nend\nrepeat 18446744073709551615\nend\nrepeat 2.0\nend\n");
    let counts: Vec<u64> = d
        .actions
        .iter()
        .map(|c| match c.action {
            Action::Repeat { count, .. } => count,
            _ => panic!("expected repeat cards only, got {:?}", c.action),
        })
        .collect();
    assert_eq!(counts, [1000, u64::MAX, 2]);
}

#[test]
fn repeat_nesting_up_to_the_cap_is_fine() {
    let depth = ovoid::deck::MAX_REPEAT_DEPTH;
    let text = format!(
        "{}draw\n{}",
        "repeat 1\n".repeat(depth),
        "end\n".repeat(depth)
    );
    let d = parse(&text);
    let mut level = &d.actions;
    for _ in 0..depth {
        match &level[..] {
            [
                ActionCard {
                    action: Action::Repeat { count: 1, body },
                    ..
                },
            ] => level = body,
            other => panic!("expected one repeat card, got {other:?}"),
        }
    }
    assert_eq!(level.len(), 1);
    assert_eq!(level[0].action, Action::Draw);
}

#[test]
fn includes_are_read_in_place_with_their_own_spans() {
    let loader = MemoryLoader::new()
        .with(
            "decks/figs/leg.deck",
            LEG.replace("view 0 0 20\ndraw\n", ""),
        )
        .with("decks/figs/pose.deck", "rotate 5 z thigh\n");
    let main = "\
include \"figs/leg.deck\"
view 0 0 20
repeat 2
  include \"figs/pose.deck\"  # inside a block
  draw
end
";
    let d = match parse_str(main, "decks/walk.deck", &loader) {
        Ok(d) => d,
        Err(e) => panic!("deck should parse, got:\n{e}"),
    };
    let (ellipsoids, joints) = leg_figure("decks/figs/leg.deck", 2);
    let expected = Deck {
        ellipsoids,
        joints,
        actions: vec![
            card(
                Action::View(DVec3::new(0.0, 0.0, 20.0)),
                "decks/walk.deck",
                2,
                1,
            ),
            card(
                Action::Repeat {
                    count: 2,
                    body: vec![
                        card(
                            rotate(5.0, Axis::Z, RotateCentre::Ellipsoid(0)),
                            "decks/figs/pose.deck",
                            1,
                            1,
                        ),
                        card(Action::Draw, "decks/walk.deck", 5, 3),
                    ],
                },
                "decks/walk.deck",
                3,
                1,
            ),
        ],
    };
    assert_eq!(d, expected);
}

#[test]
fn the_same_file_may_be_included_twice_without_a_loop() {
    let loader = MemoryLoader::new().with("step.deck", "shift 1 0 0\n");
    let d = match parse_str(
        "include \"step.deck\"\ninclude \"step.deck\"\n",
        "main.deck",
        &loader,
    ) {
        Ok(d) => d,
        Err(e) => panic!("deck should parse, got:\n{e}"),
    };
    assert_eq!(
        d.actions,
        vec![
            card(Action::Shift(DVec3::X), "step.deck", 1, 1),
            card(Action::Shift(DVec3::X), "step.deck", 1, 1),
        ]
    );
}

#[test]
fn parse_file_reads_includes_from_disk() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let sub = dir.path().join("figs");
    std::fs::create_dir(&sub).expect("a subdirectory");
    std::fs::write(sub.join("leg.deck"), LEG).expect("write leg.deck");
    std::fs::write(
        dir.path().join("main.deck"),
        "include \"figs/leg.deck\"\nground\n",
    )
    .expect("write main.deck");
    let main = dir.path().join("main.deck");
    let d = match parse_file(&main) {
        Ok(d) => d,
        Err(e) => panic!("deck should parse, got:\n{e}"),
    };
    let leg_name = dir.path().join("figs/leg.deck").display().to_string();
    let main_name = main.display().to_string();
    assert_eq!(d.ellipsoids[0].span, span(&leg_name, 2, 1));
    assert_eq!(d.actions.len(), 3);
    assert_eq!(d.actions[2], card(Action::Ground, &main_name, 2, 1));
}

#[test]
fn crlf_line_ends_and_a_byte_order_mark() {
    let d = parse("\u{feff}ellipsoid e 1 1 1\r\nshift 0 0 1\r\n");
    assert_eq!(d.ellipsoids[0].span, span("t.deck", 1, 1));
    assert_eq!(d.actions[0], card(Action::Shift(DVec3::Z), "t.deck", 2, 1));
}

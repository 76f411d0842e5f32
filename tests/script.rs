//! Running action cards: frames, repeat blocks, errors.

use glam::DVec3;
use ovoid::deck::{Action, ActionCard, Axis, Deck, EllipsoidCard, JointCard, RotateCentre, Span};
use ovoid::script::{ScriptError, frame_count, frames};

use crate::util::{span_in, v3 as v};

fn span(line: u32) -> Span {
    span_in("anim.deck", line)
}

/// Builds action cards with line numbers in order of appearance, starting
/// at line 10.
struct Cards(u32);

impl Cards {
    fn new() -> Self {
        Cards(10)
    }
    fn card(&mut self, action: Action) -> ActionCard {
        self.0 += 1;
        ActionCard {
            action,
            span: span(self.0),
        }
    }
    fn repeat(
        &mut self,
        count: u64,
        body: impl FnOnce(&mut Self) -> Vec<ActionCard>,
    ) -> ActionCard {
        self.0 += 1;
        let line = self.0;
        let body = body(self);
        self.0 += 1; // the `end` card
        ActionCard {
            action: Action::Repeat { count, body },
            span: span(line),
        }
    }
}

/// Two unit spheres a (origin) and b (0,-2,0), joined at (0,-1,0).
fn deck(actions: Vec<ActionCard>) -> Deck {
    Deck {
        ellipsoids: vec![
            EllipsoidCard {
                name: "a".into(),
                axes: v(1.0, 1.0, 1.0),
                span: span(1),
            },
            EllipsoidCard {
                name: "b".into(),
                axes: v(1.0, 1.0, 1.0),
                span: span(2),
            },
        ],
        joints: vec![JointCard {
            name: "j".into(),
            ellipsoids: [0, 1],
            offsets: [v(0.0, -1.0, 0.0), v(0.0, 1.0, 0.0)],
            span: span(3),
        }],
        actions,
    }
}

const VIEW: DVec3 = DVec3::new(0.0, 1.0, 20.0);

#[test]
fn each_draw_is_a_frame_with_the_pose_at_that_moment() {
    let mut c = Cards::new();
    let actions = vec![
        c.card(Action::View(VIEW)),              // 11
        c.card(Action::Draw),                    // 12
        c.card(Action::Shift(v(1.0, 2.0, 3.0))), // 13
        c.card(Action::View(v(1.0, 1.0, 30.0))), // 14
        c.card(Action::Draw),                    // 15
        c.card(Action::Ground),                  // 16
        c.card(Action::Bend {
            joint: 0,
            ellipsoid: 0,
            angle: 90.0,
            axis: Axis::Z,
        }), // 17
        c.card(Action::Rotate {
            angle: 180.0,
            axis: Axis::Y,
            centre: RotateCentre::Ellipsoid(0),
        }), // 18
        c.card(Action::Draw),                    // 19
    ];
    let d = deck(actions);
    assert_eq!(frame_count(&d), 3);
    let got: Vec<_> = frames(&d).unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(got.len(), 3);
    assert_eq!(got.iter().map(|f| f.index).collect::<Vec<_>>(), [1, 2, 3]);
    assert_eq!(got[0].card, span(12));
    assert_eq!(got[1].card, span(15));
    assert_eq!(got[2].card, span(19));
    assert_eq!(got[0].view, VIEW);
    assert_eq!(got[1].view, v(1.0, 1.0, 30.0));
    assert_eq!(got[0].ellipsoids[1].centre, v(0.0, -2.0, 0.0));
    assert_eq!(got[1].ellipsoids[0].centre, v(1.0, 2.0, 3.0));
    assert_eq!(got[1].ellipsoids[1].centre, v(1.0, 0.0, 3.0));
    // Ground: b's bottom at -1 goes to 0, so a (1,3,3), b (1,1,3), j (1,2,3).
    // Bend j keeping a: b turns 90° about z about (1,2,3): r = (0,-1,0) → (1,0,0),
    // b (2,2,3); ground: the bottoms are a 2, b 1, so down by 1:
    // a (1,2,3), b (2,1,3).
    // Rotate 180° about y about a's centre: b r = (1,-1,0) → (-1,-1,0): b (0,1,3).
    let last = &got[2].ellipsoids;
    assert!((last[0].centre - v(1.0, 2.0, 3.0)).length() < 1e-12);
    assert!((last[1].centre - v(0.0, 1.0, 3.0)).length() < 1e-12);
    assert_eq!(last[0].name, "a");
}

#[test]
fn draw_before_view_names_the_draw_card() {
    let mut c = Cards::new();
    let actions = vec![
        c.card(Action::Shift(v(1.0, 0.0, 0.0))),
        c.card(Action::Draw), // 12
        c.card(Action::View(VIEW)),
    ];
    let err = frames(&deck(actions)).unwrap_err();
    assert_eq!(err, ScriptError::DrawBeforeView { span: span(12) });
    let msg = err.to_string();
    assert!(
        msg.starts_with("anim.deck:12:1: error: `draw` before any `view`"),
        "{msg}"
    );

    // A draw in a repeat body before the body's view: the first pass fails.
    let mut c = Cards::new();
    let actions = vec![c.repeat(2, |c| {
        vec![c.card(Action::Draw), c.card(Action::View(VIEW))] // 12, 13
    })];
    assert_eq!(
        frames(&deck(actions)).unwrap_err(),
        ScriptError::DrawBeforeView { span: span(12) }
    );

    // A draw that never runs (repeat 0) is no error, and makes no frame.
    let mut c = Cards::new();
    let actions = vec![
        c.repeat(0, |c| vec![c.card(Action::Draw)]),
        c.card(Action::View(VIEW)),
        c.card(Action::Draw),
    ];
    let d = deck(actions);
    assert_eq!(frame_count(&d), 1);
    assert_eq!(frames(&d).unwrap().count(), 1);
}

#[test]
fn repeat_runs_its_body_n_times() {
    let mut c = Cards::new();
    let actions = vec![
        c.card(Action::View(VIEW)),
        c.repeat(3, |c| {
            vec![
                c.card(Action::Shift(v(1.0, 0.0, 0.0))),
                c.card(Action::Draw), // 14
            ]
        }),
        c.repeat(0, |c| {
            vec![
                c.card(Action::Shift(v(100.0, 0.0, 0.0))),
                c.card(Action::Draw),
            ]
        }),
        c.card(Action::Draw),
    ];
    let d = deck(actions);
    assert_eq!(frame_count(&d), 4);
    let got: Vec<_> = frames(&d).unwrap().map(Result::unwrap).collect();
    let xs: Vec<f64> = got.iter().map(|f| f.ellipsoids[0].centre.x).collect();
    assert_eq!(xs, [1.0, 2.0, 3.0, 3.0]);
    assert!(got[..3].iter().all(|f| f.card == span(14)));
}

#[test]
fn nested_repeats_multiply() {
    // repeat 2 { draw; repeat 3 { draw; repeat 0 { draw } }; repeat 4 { } } draw
    // = 2 × (1 + 3 × 1) + 1 = 9 frames.
    let mut c = Cards::new();
    let actions = vec![
        c.card(Action::View(VIEW)),
        c.repeat(2, |c| {
            vec![
                c.card(Action::Draw),
                c.repeat(3, |c| {
                    vec![
                        c.card(Action::Shift(v(0.0, 0.0, 1.0))),
                        c.card(Action::Draw),
                        c.repeat(0, |c| vec![c.card(Action::Draw)]),
                    ]
                }),
                c.repeat(4, |_| vec![]),
            ]
        }),
        c.card(Action::Draw),
    ];
    let d = deck(actions);
    assert_eq!(frame_count(&d), 9);
    let got: Vec<_> = frames(&d).unwrap().map(Result::unwrap).collect();
    assert_eq!(got.len(), 9);
    let zs: Vec<f64> = got.iter().map(|f| f.ellipsoids[0].centre.z).collect();
    assert_eq!(zs, [0.0, 1.0, 2.0, 3.0, 3.0, 4.0, 5.0, 6.0, 6.0]);
    assert_eq!(
        got.iter().map(|f| f.index).collect::<Vec<_>>(),
        (1..=9).collect::<Vec<_>>()
    );
}

#[test]
fn frame_count_saturates_and_frames_are_lazy() {
    let mut c = Cards::new();
    let actions = vec![
        c.card(Action::View(VIEW)),
        c.repeat(1_000_000_000, |c| {
            vec![c.repeat(1_000_000_000, |c| {
                vec![c.repeat(1_000_000_000, |c| {
                    vec![
                        c.card(Action::Shift(v(0.0, 0.0, 1.0))),
                        c.card(Action::Draw),
                    ]
                })]
            })]
        }),
    ];
    let d = deck(actions);
    assert_eq!(frame_count(&d), u64::MAX);
    let got: Vec<_> = frames(&d).unwrap().take(3).map(Result::unwrap).collect();
    assert_eq!(got.len(), 3);
    assert_eq!(got[2].ellipsoids[0].centre.z, 3.0);

    let mut c = Cards::new();
    let big = vec![c.repeat(u64::MAX, |c| {
        vec![c.card(Action::Draw), c.card(Action::Draw)]
    })];
    assert_eq!(frame_count(&deck(big)), u64::MAX);

    let mut c = Cards::new();
    let exact = vec![c.repeat(1_000_000_000, |c| {
        vec![
            c.repeat(7, |c| vec![c.card(Action::Draw)]),
            c.card(Action::Ground),
        ]
    })];
    assert_eq!(frame_count(&deck(exact)), 7_000_000_000);

    let mut c = Cards::new();
    let zero = vec![c.repeat(0, |c| {
        vec![c.repeat(u64::MAX, |c| vec![c.card(Action::Draw)])]
    })];
    assert_eq!(frame_count(&deck(zero)), 0);
    assert_eq!(frame_count(&deck(vec![])), 0);
}

#[test]
fn skipping_and_ranges() {
    let mut c = Cards::new();
    let actions = vec![
        c.card(Action::View(VIEW)),
        c.repeat(1_000_000, |c| {
            vec![
                c.card(Action::Shift(v(1.0, 0.0, 0.0))),
                c.card(Action::Draw),
            ]
        }),
    ];
    let d = deck(actions);
    let got: Vec<_> = frames(&d)
        .unwrap()
        .within(5, 7)
        .map(Result::unwrap)
        .collect();
    assert_eq!(got.iter().map(|f| f.index).collect::<Vec<_>>(), [5, 6, 7]);
    let xs: Vec<f64> = got.iter().map(|f| f.ellipsoids[0].centre.x).collect();
    assert_eq!(xs, [5.0, 6.0, 7.0]);
    assert_eq!(frames(&d).unwrap().within(7, 5).count(), 0);

    let mut s = frames(&d).unwrap();
    assert!(s.current_frame().is_none());
    assert_eq!(s.skip_frame().unwrap().unwrap(), 1);
    assert_eq!(s.skip_frame().unwrap().unwrap(), 2);
    let f = s.current_frame().unwrap();
    assert_eq!((f.index, f.ellipsoids[0].centre.x), (2, 2.0));
    let f = s.next_frame_where(|i| i % 10 == 0).unwrap().unwrap();
    assert_eq!((f.index, f.ellipsoids[0].centre.x), (10, 10.0));
    assert_eq!(s.frames_drawn(), 10);
    assert_eq!(s.view(), Some(VIEW));
}

#[test]
fn errors_stop_the_run_and_name_the_card() {
    let mut c = Cards::new();
    let actions = vec![
        c.card(Action::View(VIEW)),
        c.repeat(5, |c| {
            vec![
                c.card(Action::Draw),                      // 13
                c.card(Action::Shift(v(1e308, 0.0, 0.0))), // 14
            ]
        }),
    ];
    let d = deck(actions);
    let got: Vec<_> = frames(&d).unwrap().collect();
    // Frames 1 and 2, then the second shift overflows; nothing after.
    assert_eq!(got.len(), 3);
    assert!(got[0].is_ok() && got[1].is_ok());
    let err = got[2].as_ref().unwrap_err();
    assert!(matches!(err, ScriptError::Action { span: s, .. } if *s == span(14)));
    let msg = err.to_string();
    assert!(msg.starts_with("anim.deck:14:1: error: `shift`"), "{msg}");
    assert!(
        got.iter()
            .flatten()
            .all(|f| f.ellipsoids.iter().all(|e| e.centre.is_finite()))
    );

    // A bad view, found before running.
    let mut c = Cards::new();
    let actions = vec![c.card(Action::View(v(0.0, 0.0, 0.0))), c.card(Action::Draw)];
    assert!(matches!(
        frames(&deck(actions)),
        Err(ScriptError::BadView { .. })
    ));

    // A figure error passes through with the card's location.
    let mut d = deck(vec![]);
    d.joints.clear();
    let err = frames(&d).unwrap_err();
    assert!(matches!(err, ScriptError::Figure(_)));
    assert!(
        err.to_string()
            .starts_with("anim.deck:2:1: error: ellipsoid `b`")
    );

    // A bend naming an ellipsoid not on the joint.
    let mut d = deck(vec![]);
    d.ellipsoids.push(EllipsoidCard {
        name: "c".into(),
        axes: v(1.0, 1.0, 1.0),
        span: span(4),
    });
    d.joints.push(JointCard {
        name: "k".into(),
        ellipsoids: [1, 2],
        offsets: [v(0.0, -1.0, 0.0), v(0.0, 1.0, 0.0)],
        span: span(5),
    });
    let mut c = Cards::new();
    d.actions = vec![c.card(Action::Bend {
        joint: 1,
        ellipsoid: 0,
        angle: 10.0,
        axis: Axis::X,
    })];
    let got: Vec<_> = frames(&d).unwrap().collect();
    assert_eq!(got.len(), 1);
    let msg = got[0].as_ref().unwrap_err().to_string();
    assert!(msg.starts_with("anim.deck:11:1: error: `bend`"), "{msg}");
}

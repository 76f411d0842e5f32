//! Helpers shared by the integration tests: the `ovoid` binary, the bundled
//! decks, hand-made sheets, the built-in device profiles, and the larger
//! fixtures of the engine and link tests.

pub mod bin;
pub mod cards;
pub mod crease_oracle;
pub mod decks;
pub mod link;
pub mod numbers;
pub mod oracle;
pub mod profiles;
pub mod scene;
pub mod sheets;
pub mod watch;

pub use bin::{assert_mentions, ovoid, ovoid_in, resume_command, text};
pub use cards::{span_in, v3};
pub use decks::{all_decks, decks, repo};
pub use numbers::{lcg, seg_dist};
pub use profiles::{profile, registry};
pub use sheets::{a4_sheet, clipped, paper_of, sheet_on, v};

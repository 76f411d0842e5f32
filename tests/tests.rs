//! The integration tests, in one binary (ripgrep's layout): each former
//! test binary is a module here, the helpers they share are modules too.
//! `cargo test --test tests NAME::` runs one of them, e.g.
//! `cargo test --test tests preview::`.

// Shared helpers.
mod util;

// The tests.
mod actions;
mod anim_errors;
mod animate;
mod cli;
mod cohen;
mod colour;
mod creases;
mod deck_errors;
mod deck_parse;
mod device_cli;
mod device_clip;
mod device_gcode_oracle;
mod device_hp2xx;
mod device_hpgl;
mod device_profiles;
mod device_roundtrip;
mod device_snapshots;
mod docs;
mod error_style;
mod exact;
mod exact_decks;
mod grbl_firmware;
mod hidden;
mod lang1974;
mod link_cli;
mod link_faults;
mod link_hpgl_timing;
mod link_journal;
mod link_marlin;
mod link_replies;
mod link_stream;
mod link_timing;
mod memory;
mod optimize_cli;
mod optimize_input;
mod optimize_order;
mod optimize_props;
mod preview;
mod preview_cli;
mod script;
mod signals;
mod sim_errors;
mod sim_time;
mod watch;
mod watch_browser;

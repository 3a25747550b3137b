//! Verification against closed forms (validation.md). One module per family of cases:
//! `elastic` (E1–E4, stage `preload`); the creep cases (C1–C5) go in another module of this
//! binary. Long cases are `#[ignore = "release: long verification run"]`: run them with
//! `cargo test --release --test verification -- --ignored`.

mod common;

#[path = "verification/elastic.rs"]
mod elastic;

#[path = "verification/creep.rs"]
mod creep;

#[path = "verification/lsmps.rs"]
mod lsmps;

#[path = "verification/sdirk.rs"]
mod sdirk;

#[path = "verification/lifted.rs"]
mod lifted;

#[path = "verification/lifted_creep.rs"]
mod lifted_creep;

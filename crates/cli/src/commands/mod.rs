//! One module per subcommand.

pub mod bench;
pub mod experiment;
pub mod psm;
pub mod reproduce;
pub mod run;
pub mod scene;

//! One module per subcommand.

pub mod bench;
pub mod psm;
pub mod run;
pub mod scene;

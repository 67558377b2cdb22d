//! One module per subcommand.

pub mod psm;

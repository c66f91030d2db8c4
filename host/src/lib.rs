//! fixel-host

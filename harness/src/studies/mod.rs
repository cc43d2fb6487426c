//! Measurements of the methods against the exact reference, and the studies behind the kit's
//! defaults. Each file is one study; the CLI (`cli/`) prints their tables.

pub mod accuracy;
pub mod bench;
pub mod compare;
pub mod cssm2_variants;
pub mod diagnostics;
pub mod incidence;
pub mod particles_fog;
pub mod stress;
pub mod temporal;
pub mod temporal_plots;

//! # quadload-planner
//!
//! Will own the OBCA trajectory planner (scenario files, the NLP, IPOPT through `ipopt-sys`,
//! warm start, verification, `reference.csv`). Not built yet: see issue 3. It will take its
//! dynamics and Jacobians from `quadload-physics`.

//! # quadload-ipopt
//!
//! A small safe wrapper over [`ipopt_sys`] (the `cnlp` C shim of `ipopt-sys` 0.6), linked to the
//! system IPOPT (Debian 12: 3.11.9 with MUMPS).
//!
//! Implement [`Problem`] for a nonlinear program
//!
//! ```text
//! minimize f(x)  subject to  x_L <= x <= x_U,  g_L <= g(x) <= g_U
//! ```
//!
//! and call [`solve`]. Everything is `f64`, sizes are `usize`, sparse matrices are given as
//! fixed `(row, col)` patterns (0-based) plus value arrays in the same order.
//!
//! # Safety and failure model
//!
//! - Every C callback runs the user code inside [`std::panic::catch_unwind`]: a panic never
//!   crosses the C/C++ frames. After the first panic the wrapper stops IPOPT as soon as it can
//!   (every later callback returns `false` without calling user code, the intermediate callback
//!   requests a stop) and [`solve`] returns [`IpoptError::CallbackPanicked`].
//! - Dimensions, sparsity patterns (indices in range, Hessian in the lower triangle), bounds
//!   (no NaN, `lower <= upper`) and the starting point (finite) are checked on the Rust side
//!   before IPOPT is called. Value arrays handed to the callbacks have exactly the length of the
//!   corresponding structure, so a callback can't write past them (an out-of-range index panics
//!   and is reported as above).
//! - Options are passed one by one; the first option IPOPT refuses (unknown name, value of the
//!   wrong type or out of range, string not in the list of valid values) gives
//!   [`IpoptError::InvalidOption`] naming it. IPOPT itself also prints a message and the
//!   option's documentation on stdout (its console journal is only silenced by `print_level`
//!   when the solve starts, after the options are set).
//! - Options IPOPT only refuses when the solve starts (status `Invalid_Option`, e.g.
//!   `linear_solver` = `ma27` without the HSL library) give [`IpoptError::OptionsRefused`].
//! - Every other IPOPT outcome, including failures such as an infeasible problem or the
//!   iteration limit, is `Ok(Solution)` with its [`SolveStatus`]; `Err` is reserved for problems
//!   on the wrapper's side (invalid problem, refused option, panic, output file, re-entrant
//!   call).
//!
//! # Threads
//!
//! IPOPT with MUMPS is not guaranteed to be thread-safe (sequential MUMPS and parts of IPOPT
//! 3.11 keep global state). All calls to [`solve`] in the process are therefore serialized by a
//! global lock: calling it from several threads is safe, the solves simply run one after the
//! other. Calling [`solve`] from inside one of its own callbacks (a nested solve) would deadlock
//! on that lock and is refused with [`IpoptError::Reentrant`]. The lock only covers this module:
//! other code of the process that calls IPOPT or MUMPS directly is not serialized with it.
//!
//! Solves are reproducible: the same problem and options give the same iterates, whatever
//! ran before in the process. Debian's MUMPS orders with SCOTCH on `mumps_pivot_order = 3`,
//! whose random generator and threads would otherwise change the ordering from one solve to
//! the next; [`solve`] pins SCOTCH to one thread ([`SCOTCH_THREADS_VARIABLE`], unless the
//! environment sets it) and resets its generator before every solve.
//!
//! # Log
//!
//! Quiet by default (`print_level` 0, IPOPT's banner suppressed). Raise
//! [`Options::print_level`] for the log on stdout, or set [`Options::output_file`] (with
//! [`Options::file_print_level`], 5 by default) to get the whole log in a file while the console
//! stays quiet. The file is complete when [`solve`] returns. `ipopt.opt` in the current
//! directory is ignored (option `option_file_name` is set to `""`), so results don't depend on
//! the working directory; set `option_file_name` in [`Options::extra`] to read an options file.
//!
//! # Iteration count
//!
//! The C shim does not return IPOPT's statistics; the count in [`Solution::iterations`] is the
//! iteration number of the last call of IPOPT's intermediate callback, which is called once for
//! the starting point (iteration 0), then once per accepted iterate, restoration iterations
//! included (the iterate where the restoration phase hands back to the regular algorithm is
//! reported twice, once in each mode). It equals the "Number of Iterations" of IPOPT's log,
//! except when IPOPT stops *inside* the restoration phase (typically
//! `Infeasible_Problem_Detected`): IPOPT 3.11 then leaves its own counter one behind (it sets it
//! to the restoration count minus one, expecting to increment it on return), while the
//! callback has already reported the final restoration iterate, so `iterations` is the log's
//! count plus one, and `last_iteration.restoration` is `true`.
//!
//! # IPOPT 3.11 pitfalls
//!
//! - Options of newer IPOPT versions don't exist (e.g. `max_wall_time`, 3.14): use
//!   `max_cpu_time`. Only `linear_solver` = `mumps` is available in Debian's build (the HSL
//!   solvers are accepted as values but fail at solve time).
//! - Infinite bounds: the wrapper sets `nlp_lower_bound_inf` = -1e19 and `nlp_upper_bound_inf` =
//!   1e19 and passes `±f64::INFINITY` as those values (if you override them in
//!   [`Options::extra`] the overriding values are used). Finite bounds beyond ±1e19 are also
//!   treated as absent by IPOPT.

mod callbacks;
mod error;
mod options;
mod prepare;
mod problem;
mod solution;
mod solve;

pub use error::IpoptError;
pub use options::{OptionValue, Options, ProgressCallback};
pub use problem::{Problem, BOUND_INFINITY};
pub use solution::{IterationInfo, Solution, SolveStatus};
pub use solve::{solve, SCOTCH_THREADS_VARIABLE};

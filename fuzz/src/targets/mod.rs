//! The fuzz targets: one per parser of outside input.
//!
//! A target is a `fn(&[u8]) -> Outcome`: it gives the bytes to the real parser (as UTF-8,
//! invalid bytes replaced, where the parser reads text: the project's readers refuse
//! non-UTF-8 files before parsing), and when the parser accepts them it does what a user
//! does next and asserts what must hold. A refusal is [`Outcome::Refused`] with the
//! parser's message; a broken invariant is a panic, which the engine reports as a crash.
//!
//! What must hold for every target: a refusal's message is not empty and names what it is
//! about as the format's documentation promises (the origin file, the line, the field);
//! what was accepted reads back the same after the format's writer, where it has one.

mod description;
mod reference;
mod scenario;
mod ssd;
pub(crate) mod state;
mod sweep;
mod table;

pub(crate) use reference::fixture_reference;

/// What the parser made of one input.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Parsed, and what follows in a user's hands held.
    Accepted,
    /// Refused with this message.
    Refused(String),
}

impl Outcome {
    /// A refusal, after checking that its message says something.
    pub fn refused(message: String) -> Outcome {
        assert!(
            !message.trim().is_empty(),
            "a refusal must say why (empty error message)"
        );
        Outcome::Refused(message)
    }

    /// A short class of the outcome: the first six words of the refusal's message that are
    /// letters only, outside quotes (numbers, quoted text, paths and values echoed from the
    /// input left out). A new class marks an input that reached a check no earlier input
    /// reached, which the engine keeps.
    pub fn class(&self) -> String {
        match self {
            Outcome::Accepted => "accepted".into(),
            Outcome::Refused(message) => {
                let mut unquoted = String::new();
                for (i, part) in message.split('"').enumerate() {
                    if i % 2 == 0 {
                        unquoted.push_str(part);
                        unquoted.push(' ');
                    }
                }
                unquoted
                    .split(|c: char| c.is_whitespace() || c == ':' || c == ',')
                    .filter(|w| !w.is_empty() && w.len() <= 20)
                    .filter(|w| w.chars().all(|c| c.is_ascii_alphabetic()))
                    .take(6)
                    .collect::<Vec<_>>()
                    .join(" ")
            }
        }
    }
}

/// How the mutation engine treats a target's inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Lines, numbers written as text, tokens.
    Text,
    /// Little-endian fields.
    Binary,
}

/// One fuzz target.
pub struct Target {
    /// The name on the command line and of the corpus folders.
    pub name: &'static str,
    /// What it exercises, for `quadload-fuzz list` and the README.
    pub about: &'static str,
    pub format: Format,
    /// Tokens of the format, for the mutation engine.
    pub dictionary: &'static [&'static str],
    /// How long one input may run before it counts as a hang (the watchdog's limit).
    pub time_limit_seconds: u64,
    pub run: fn(&[u8]) -> Outcome,
}

/// The time limit of a parser's input: none of them needs more than milliseconds.
pub const TIME_LIMIT_SECONDS: u64 = 10;

/// Every target, in the order `all` runs them.
pub const TARGETS: &[Target] = &[
    scenario::TARGET,
    reference::REFERENCE,
    reference::CORRIDOR,
    table::TARGET,
    description::OURS,
    description::MASTER,
    ssd::TARGET,
    state::PLANT,
    state::LQR,
    state::MPC,
    sweep::TARGET,
];

/// The target of a name.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS
        .iter()
        .chain(SELF_TESTS.iter())
        .find(|t| t.name == name)
}

/// Targets that fail on purpose, for the tests of the guards (not part of `all`).
pub const SELF_TESTS: &[Target] = &[
    Target {
        name: "self-test-panic",
        about: "panics on an input starting with \"boom\"",
        format: Format::Text,
        dictionary: &["boom"],
        time_limit_seconds: TIME_LIMIT_SECONDS,
        run: |bytes| {
            assert!(!bytes.starts_with(b"boom"), "the self-test input says boom");
            Outcome::Accepted
        },
    },
    Target {
        name: "self-test-allocation",
        about: "asks for a 1 GiB buffer on an input starting with \"big\"",
        format: Format::Text,
        dictionary: &["big"],
        time_limit_seconds: TIME_LIMIT_SECONDS,
        run: |bytes| {
            if bytes.starts_with(b"big") {
                let buffer = vec![1u8; 1 << 30];
                std::hint::black_box(&buffer);
            }
            Outcome::Accepted
        },
    },
    Target {
        name: "self-test-hang",
        about: "never returns on an input starting with \"hang\"",
        format: Format::Text,
        dictionary: &["hang"],
        time_limit_seconds: TIME_LIMIT_SECONDS,
        run: |bytes| {
            while bytes.starts_with(b"hang") {
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            Outcome::Accepted
        },
    },
    Target {
        name: "self-test-stack",
        about: "recurses without end on an input starting with \"deep\"",
        format: Format::Text,
        dictionary: &["deep"],
        time_limit_seconds: TIME_LIMIT_SECONDS,
        run: |bytes| {
            #[allow(unconditional_recursion)]
            fn down(depth: u64) -> u64 {
                let frame = std::hint::black_box([depth; 64]);
                frame[0] + down(depth + 1)
            }
            if bytes.starts_with(b"deep") {
                std::hint::black_box(down(0));
            }
            Outcome::Accepted
        },
    },
];

/// The input as the text a file reader would hand the parser.
pub(crate) fn text(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

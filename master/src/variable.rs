//! The model variables of an FMU as the master needs them: name, value reference, type,
//! causality, variability and `initial`, with the defaults of the FMI 2.0 standard filled in as
//! fmpy fills them in. A leaf module: it depends on nothing else of the crate.

use fmi::fmi2::schema::{Causality, Initial, Variability};

/// The FMI 2.0 type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    /// Set and read through `fmi2SetInteger` / `fmi2GetInteger`.
    Enumeration,
}

impl VarType {
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        }
    }

    /// Whether values of `self` and `other` pass through the same FMI functions
    /// (an Enumeration is an Integer on the wire).
    pub fn same_as(self, other: VarType) -> bool {
        let wire = |ty| match ty {
            VarType::Enumeration => VarType::Integer,
            ty => ty,
        };
        wire(self) == wire(other)
    }
}

/// One scalar variable, with the defaults of the standard (as fmpy fills them in).
#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` only for the independent variable.
    pub initial: Option<Initial>,
    /// For a Real state derivative: the 1-based index of its state.
    pub derivative_of: Option<u32>,
}

impl Variable {
    /// fmpy's `settable_in_instantiated`.
    pub fn settable_in_instantiated(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant
                && matches!(self.initial, Some(Initial::Approx) | Some(Initial::Exact)))
    }

    /// fmpy's `settable_in_initialization_mode`.
    pub fn settable_in_initialization_mode(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality != Causality::Parameter && self.variability == Variability::Tunable)
            || (self.variability != Variability::Constant
                && matches!(self.initial, Some(Initial::Exact)))
    }

    /// Continuous Real inputs are interpolated; everything else from a table is held.
    pub fn is_continuous_real(&self) -> bool {
        self.ty == VarType::Real
            && !matches!(
                self.variability,
                Variability::Discrete | Variability::Tunable
            )
    }
}

/// A causality/variability pair that FMI 2.0 forbids.
#[derive(Debug, thiserror::Error)]
#[error(
    "variable \"{name}\" has an illegal combination of causality=\"{causality}\" and \
     variability=\"{variability}\""
)]
pub struct IllegalCombination {
    pub name: String,
    pub causality: Causality,
    pub variability: Variability,
}

/// The default `initial` for a causality/variability pair (FMI 2.0 table, as fmpy uses it).
pub fn default_initial(
    name: &str,
    causality: &Causality,
    variability: Variability,
) -> Result<Option<Initial>, IllegalCombination> {
    use Causality as C;
    use Variability as V;
    let exact = Some(Initial::Exact);
    let calculated = Some(Initial::Calculated);
    Ok(match (variability, causality) {
        (V::Constant, C::Output | C::Local) => exact,
        (V::Fixed | V::Tunable, C::Parameter) => exact,
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => calculated,
        (V::Discrete | V::Continuous, C::Input) => exact,
        (V::Discrete | V::Continuous, C::Output | C::Local) => calculated,
        (V::Continuous, C::Independent) => None,
        _ => {
            return Err(IllegalCombination {
                name: name.to_string(),
                causality: causality.clone(),
                variability,
            })
        }
    })
}

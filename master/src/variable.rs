//! The model variables of an FMU as the master needs them: name, value reference, type,
//! causality, variability and `initial`, with the defaults of the standard filled in as fmpy
//! fills them in, for FMI 2.0 and FMI 3.0 alike ([`Fmi3Detail`] holds what FMI 3.0 adds: its
//! eleven numeric types, arrays, units, structural parameters). A leaf module: it depends on
//! nothing else of the crate.
//!
//! What must hold: [`VarType`] is the kind of value the master records and connects (an FMI
//! 3.0 Float32 is a Real, its Int8 .. UInt64 are Integers); [`Variable::wire`] is how the
//! values cross the C ABI (the function family that reads and writes them), and
//! [`Variable::count`] how many values one variable holds (the product of its dimensions).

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
    /// FMI 3.0 only: its exact type, dimensions, unit (`None` for FMI 2.0 variables).
    pub fmi3: Option<Box<Fmi3Detail>>,
}

/// The types of FMI 3.0 variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fmi3Type {
    Float64,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    /// Read and written as Int64.
    Enumeration,
}

impl Fmi3Type {
    /// The element name in modelDescription.xml (and in SSP 2.0 connector types).
    pub fn name(self) -> &'static str {
        match self {
            Fmi3Type::Float64 => "Float64",
            Fmi3Type::Float32 => "Float32",
            Fmi3Type::Int8 => "Int8",
            Fmi3Type::UInt8 => "UInt8",
            Fmi3Type::Int16 => "Int16",
            Fmi3Type::UInt16 => "UInt16",
            Fmi3Type::Int32 => "Int32",
            Fmi3Type::UInt32 => "UInt32",
            Fmi3Type::Int64 => "Int64",
            Fmi3Type::UInt64 => "UInt64",
            Fmi3Type::Boolean => "Boolean",
            Fmi3Type::String => "String",
            Fmi3Type::Binary => "Binary",
            Fmi3Type::Enumeration => "Enumeration",
        }
    }

    /// The kind of value the master records and connects.
    pub fn var_type(self) -> VarType {
        match self {
            Fmi3Type::Float64 | Fmi3Type::Float32 => VarType::Real,
            Fmi3Type::Boolean => VarType::Boolean,
            // Neither is recorded or connected; both are set from text.
            Fmi3Type::String | Fmi3Type::Binary => VarType::String,
            Fmi3Type::Enumeration => VarType::Enumeration,
            _ => VarType::Integer,
        }
    }

    /// The inclusive range of an integer type (Enumeration: Int64's).
    pub fn integer_range(self) -> Option<(i128, i128)> {
        Some(match self {
            Fmi3Type::Int8 => (i8::MIN as i128, i8::MAX as i128),
            Fmi3Type::UInt8 => (0, u8::MAX as i128),
            Fmi3Type::Int16 => (i16::MIN as i128, i16::MAX as i128),
            Fmi3Type::UInt16 => (0, u16::MAX as i128),
            Fmi3Type::Int32 => (i32::MIN as i128, i32::MAX as i128),
            Fmi3Type::UInt32 => (0, u32::MAX as i128),
            Fmi3Type::Int64 | Fmi3Type::Enumeration => (i64::MIN as i128, i64::MAX as i128),
            Fmi3Type::UInt64 => (0, u64::MAX as i128),
            _ => return None,
        })
    }
}

/// One dimension of an FMI 3.0 array variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimension {
    Fixed(u64),
    /// The size is the value of this (structural parameter or constant) variable.
    Variable(u32),
}

/// What FMI 3.0 adds to a variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Fmi3Detail {
    pub ty: Fmi3Type,
    /// Empty for a scalar.
    pub dimensions: Vec<Dimension>,
    /// The sizes of `dimensions`, resolved with the structural parameters' start values.
    pub shape: Vec<usize>,
    /// Its unit, given directly or by its declared type.
    pub unit: Option<String>,
    /// `causality="structuralParameter"` (shown as a parameter).
    pub structural: bool,
}

/// How a variable's values cross the C ABI: the family of functions reading and writing it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wire {
    /// fmi2GetReal / fmi2SetReal.
    Fmi2Real,
    /// fmi2GetInteger (Integer and Enumeration variables).
    Fmi2Integer,
    /// fmi2GetBoolean (a C int).
    Fmi2Boolean,
    Fmi2String,
    /// fmi3GetFloat64, fmi3GetInt8, ...
    Fmi3(Fmi3Type),
}

impl Variable {
    /// The function family its values pass through.
    pub fn wire(&self) -> Wire {
        match &self.fmi3 {
            // An Enumeration passes through fmi3GetInt64 like an Int64.
            Some(d) if d.ty == Fmi3Type::Enumeration => Wire::Fmi3(Fmi3Type::Int64),
            Some(d) => Wire::Fmi3(d.ty),
            None => match self.ty {
                VarType::Real => Wire::Fmi2Real,
                VarType::Integer | VarType::Enumeration => Wire::Fmi2Integer,
                VarType::Boolean => Wire::Fmi2Boolean,
                VarType::String => Wire::Fmi2String,
            },
        }
    }

    /// How many values it holds: 1, or the product of an array's dimensions.
    pub fn count(&self) -> usize {
        self.fmi3
            .as_ref()
            .map_or(1, |d| d.shape.iter().product::<usize>())
    }

    /// Whether it is an array (FMI 3.0 variables with dimensions).
    pub fn is_array(&self) -> bool {
        self.fmi3.as_ref().is_some_and(|d| !d.dimensions.is_empty())
    }

    /// Its type as its standard names it (`Real`, or FMI 3.0's `Float32`, `Binary`, ...).
    pub fn type_name(&self) -> &'static str {
        match &self.fmi3 {
            Some(d) => d.ty.name(),
            None => self.ty.name(),
        }
    }

    /// The recorded column names: its name, or `name[i,j]` (1-based) per array element in
    /// row-major order.
    pub fn column_names(&self) -> Vec<String> {
        let shape = match &self.fmi3 {
            Some(d) if !d.dimensions.is_empty() => &d.shape,
            _ => return vec![self.name.clone()],
        };
        let count: usize = shape.iter().product();
        (0..count)
            .map(|mut flat| {
                let mut index = vec![0; shape.len()];
                for (k, n) in shape.iter().enumerate().rev() {
                    index[k] = flat % n + 1;
                    flat /= n;
                }
                let index: Vec<String> = index.iter().map(usize::to_string).collect();
                format!("{}[{}]", self.name, index.join(","))
            })
            .collect()
    }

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

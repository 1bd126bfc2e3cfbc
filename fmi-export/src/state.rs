//! Bytes of a serialized FMU state: the little-endian [`Reader`], and [`StateFields`], the
//! one description of a model's serialized fields that serves both writing and reading.
//!
//! What must hold: a model lists its fields once, in one function generic over
//! [`StateFields`]; [`StateWriter`] runs it to append the values, [`Reader`] runs it to
//! overwrite them, so the order of writing and reading cannot drift apart.

use crate::error::StateError;

/// One pass over a model's serialized fields: writing copies each value out, reading
/// overwrites it. A field read back is exactly the value written (f64 bit for bit).
pub trait StateFields {
    fn f64(&mut self, value: &mut f64) -> Result<(), StateError>;
    fn u8(&mut self, value: &mut u8) -> Result<(), StateError>;
    fn u32(&mut self, value: &mut u32) -> Result<(), StateError>;
    /// A length (`u32`) and the UTF-8 bytes.
    fn string(&mut self, value: &mut String) -> Result<(), StateError>;

    fn f64s(&mut self, values: &mut [f64]) -> Result<(), StateError> {
        values.iter_mut().try_for_each(|v| self.f64(v))
    }

    /// The bits of the `i32` as a `u32`.
    fn i32(&mut self, value: &mut i32) -> Result<(), StateError> {
        let mut bits = *value as u32;
        self.u32(&mut bits)?;
        *value = bits as i32;
        Ok(())
    }

    /// One byte, 1 for true.
    fn bool(&mut self, value: &mut bool) -> Result<(), StateError> {
        let mut byte = u8::from(*value);
        self.u8(&mut byte)?;
        *value = byte == 1;
        Ok(())
    }

    /// NaN for `None` (a stored value is never NaN).
    fn optional_f64(&mut self, value: &mut Option<f64>) -> Result<(), StateError> {
        let mut x = value.unwrap_or(f64::NAN);
        self.f64(&mut x)?;
        *value = (!x.is_nan()).then_some(x);
        Ok(())
    }
}

/// A model whose whole FMU state is one field list: [`FieldListed::write_state`] and
/// [`FieldListed::read_state`] are its `Model::serialize` and `Model::deserialize`.
///
/// What must hold: a state is read into a fresh model (never into the running one), every
/// byte is consumed, and the model's own [`FieldListed::check_restored`] accepts it before it
/// replaces the running model, so a corrupt state leaves the instance as it was.
pub trait FieldListed: Clone {
    /// What the messages call the model (`sensor`, `estimator`).
    const NOUN: &'static str;

    /// The model as instantiation makes it: the one a state is read into.
    fn fresh() -> Self;

    /// The fields, in the one order of writing and reading.
    fn state_fields(&mut self, fields: &mut impl StateFields) -> Result<(), StateError>;

    /// Whether a read state is one the model's setters and initialization would have made.
    fn check_restored(&self) -> Result<(), crate::ModelError>;

    fn write_state(&self, out: &mut Vec<u8>) {
        // Writing never fails; the copy only lends its fields to the one field list (a
        // writer over `&self` would be a second list that could drift from the reader's).
        let _ = self.clone().state_fields(&mut StateWriter::new(out));
    }

    fn read_state(&mut self, bytes: &[u8]) -> Result<(), crate::ModelError> {
        let mut reader = Reader::new(bytes);
        let mut restored = Self::fresh();
        restored.state_fields(&mut reader)?;
        if !reader.is_empty() {
            return Err(StateError::TrailingBytes(Self::NOUN).into());
        }
        restored.check_restored()?;
        *self = restored;
        Ok(())
    }
}

/// Appends each field to a byte buffer.
pub struct StateWriter<'a> {
    out: &'a mut Vec<u8>,
}

impl<'a> StateWriter<'a> {
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        Self { out }
    }
}

impl StateFields for StateWriter<'_> {
    fn f64(&mut self, value: &mut f64) -> Result<(), StateError> {
        self.out.extend_from_slice(&value.to_le_bytes());
        Ok(())
    }

    fn u8(&mut self, value: &mut u8) -> Result<(), StateError> {
        self.out.push(*value);
        Ok(())
    }

    fn u32(&mut self, value: &mut u32) -> Result<(), StateError> {
        self.out.extend_from_slice(&value.to_le_bytes());
        Ok(())
    }

    fn string(&mut self, value: &mut String) -> Result<(), StateError> {
        self.out
            .extend_from_slice(&(value.len() as u32).to_le_bytes());
        self.out.extend_from_slice(value.as_bytes());
        Ok(())
    }
}

/// Little-endian reader over serialized bytes; as [`StateFields`] it overwrites each field
/// with the value read.
pub struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    pub fn take(&mut self, n: usize) -> Result<&'a [u8], StateError> {
        if self.bytes.len() < n {
            return Err(StateError::Truncated);
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    pub fn u8(&mut self) -> Result<u8, StateError> {
        Ok(self.take(1)?[0])
    }

    pub fn u32(&mut self) -> Result<u32, StateError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub fn f64(&mut self) -> Result<f64, StateError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_le_bytes(a))
    }

    pub fn rest(&mut self) -> &'a [u8] {
        std::mem::take(&mut self.bytes)
    }

    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }
}

impl StateFields for Reader<'_> {
    fn f64(&mut self, value: &mut f64) -> Result<(), StateError> {
        *value = Reader::f64(self)?;
        Ok(())
    }

    fn u8(&mut self, value: &mut u8) -> Result<(), StateError> {
        *value = Reader::u8(self)?;
        Ok(())
    }

    fn u32(&mut self, value: &mut u32) -> Result<(), StateError> {
        *value = Reader::u32(self)?;
        Ok(())
    }

    fn string(&mut self, value: &mut String) -> Result<(), StateError> {
        let n = Reader::u32(self)? as usize;
        *value = String::from_utf8(self.take(n)?.to_vec()).map_err(|_| StateError::NotUtf8)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::{Reader, StateFields, StateWriter};

    #[derive(Debug, PartialEq)]
    struct Sample {
        x: f64,
        n: i32,
        flag: bool,
        maybe: Option<f64>,
        text: String,
    }

    impl Sample {
        fn fields(&mut self, f: &mut impl StateFields) -> Result<(), crate::StateError> {
            f.f64(&mut self.x)?;
            f.i32(&mut self.n)?;
            f.bool(&mut self.flag)?;
            f.optional_f64(&mut self.maybe)?;
            f.string(&mut self.text)
        }
    }

    #[test]
    fn one_field_list_writes_and_reads_the_same_values() {
        let mut written = Sample {
            x: -0.1,
            n: -7,
            flag: true,
            maybe: None,
            text: "résumé".into(),
        };
        let mut bytes = Vec::new();
        written.fields(&mut StateWriter::new(&mut bytes)).unwrap();
        let mut read = Sample {
            x: 0.0,
            n: 0,
            flag: false,
            maybe: Some(1.0),
            text: String::new(),
        };
        let mut reader = Reader::new(&bytes);
        read.fields(&mut reader).unwrap();
        assert!(reader.is_empty());
        assert_eq!(read, written);
        let mut short = Reader::new(&bytes[..bytes.len() - 1]);
        assert!(read.fields(&mut short).is_err());
    }

    /// A model that refuses negative values when restored.
    #[derive(Clone, Debug, PartialEq)]
    struct Positive(f64);

    impl super::FieldListed for Positive {
        const NOUN: &'static str = "positive";

        fn fresh() -> Self {
            Positive(1.0)
        }

        fn state_fields(&mut self, f: &mut impl StateFields) -> Result<(), crate::StateError> {
            f.f64(&mut self.0)
        }

        fn check_restored(&self) -> Result<(), crate::ModelError> {
            if self.0 < 0.0 {
                return Err(crate::ModelError::Invalid("negative".into()));
            }
            Ok(())
        }
    }

    #[test]
    fn a_field_listed_state_is_restored_whole_or_not_at_all() {
        use super::FieldListed;
        let mut bytes = Vec::new();
        Positive(2.5).write_state(&mut bytes);
        let mut running = Positive(7.0);
        running.read_state(&bytes).unwrap();
        assert_eq!(running, Positive(2.5));

        let mut trailing = bytes.clone();
        trailing.push(0);
        let err = running.read_state(&trailing).unwrap_err();
        assert!(err.to_string().contains("positive"), "{err}");
        assert!(running.read_state(&bytes[..4]).is_err());
        let mut negative = Vec::new();
        Positive(-1.0).write_state(&mut negative);
        assert!(running.read_state(&negative).is_err());
        // Each refusal left the running model as it was.
        assert_eq!(running, Positive(2.5));
    }
}

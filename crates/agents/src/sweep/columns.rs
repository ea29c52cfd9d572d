//! A sweep row's columns, read from its serde form: the one place the CSV writer, the JSON writer
//! and the Python module learn a row's column names, order and values, so that a field added to
//! [`RunRow`](super::RunRow) or [`Score`](super::Score) reaches all three.
//!
//! [`columns`] serialises a row through a small serde serializer that records each field (or
//! flattened field) in declaration order as a [`Column`]. Enums write their serde names
//! (`end = completed`), options their value or [`Value::Missing`].

use std::fmt;

use serde::ser::{self, Impossible, Serialize};

/// One column's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A string, or an enum's serde name.
    Text(String),
    /// A whole number.
    Int(i128),
    /// A float.
    Float(f64),
    /// An absent option.
    Missing,
}

impl Value {
    /// The value as a CSV field: floats in shortest round-trip form, an absent value empty.
    pub fn csv_text(&self) -> String {
        match self {
            Value::Text(s) => s.clone(),
            Value::Int(i) => i.to_string(),
            Value::Float(f) => f.to_string(),
            Value::Missing => String::new(),
        }
    }
}

/// A named column of a row.
pub type Column = (String, Value);

/// Why a value cannot be a row of columns (a nested table, a sequence): a bug in the row type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a sweep row's column cannot hold {0}")]
pub struct ColumnsError(String);

impl ser::Error for ColumnsError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        ColumnsError(msg.to_string())
    }
}

/// The columns of `row`, a struct of plain fields (flattened structs included), in order.
pub fn columns<T: Serialize + ?Sized>(row: &T) -> Result<Vec<Column>, ColumnsError> {
    let mut out = Vec::new();
    row.serialize(Row { out: &mut out })?;
    Ok(out)
}

/// The serializer of the row itself: a struct, or the map serde makes of a struct with a
/// flattened field.
struct Row<'a> {
    out: &'a mut Vec<Column>,
}

/// The serializer of one column's value.
struct Cell;

fn refuse<T>(what: &str) -> Result<T, ColumnsError> {
    Err(ColumnsError(what.to_string()))
}

impl<'a> ser::Serializer for Row<'a> {
    type Ok = ();
    type Error = ColumnsError;
    type SerializeSeq = Impossible<(), ColumnsError>;
    type SerializeTuple = Impossible<(), ColumnsError>;
    type SerializeTupleStruct = Impossible<(), ColumnsError>;
    type SerializeTupleVariant = Impossible<(), ColumnsError>;
    type SerializeMap = RowMap<'a>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Impossible<(), ColumnsError>;

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, ColumnsError> {
        Ok(self)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<RowMap<'a>, ColumnsError> {
        Ok(RowMap {
            out: self.out,
            key: None,
        })
    }
    fn serialize_bool(self, _: bool) -> Result<(), ColumnsError> {
        refuse("a row that is a bool")
    }
    fn serialize_i8(self, _: i8) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_i16(self, _: i16) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_i32(self, _: i32) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_i64(self, _: i64) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_u8(self, _: u8) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_u16(self, _: u16) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_u32(self, _: u32) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_u64(self, _: u64) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_f32(self, _: f32) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_f64(self, _: f64) -> Result<(), ColumnsError> {
        refuse("a row that is a number")
    }
    fn serialize_char(self, _: char) -> Result<(), ColumnsError> {
        refuse("a row that is a char")
    }
    fn serialize_str(self, _: &str) -> Result<(), ColumnsError> {
        refuse("a row that is a string")
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), ColumnsError> {
        refuse("a row that is bytes")
    }
    fn serialize_none(self) -> Result<(), ColumnsError> {
        refuse("a row that is absent")
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), ColumnsError> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), ColumnsError> {
        refuse("a row that is ()")
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), ColumnsError> {
        refuse("a row that is a unit struct")
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<(), ColumnsError> {
        refuse("a row that is an enum")
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), ColumnsError> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), ColumnsError> {
        refuse("a row that is an enum")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, ColumnsError> {
        refuse("a row that is a sequence")
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, ColumnsError> {
        refuse("a row that is a tuple")
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, ColumnsError> {
        refuse("a row that is a tuple")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, ColumnsError> {
        refuse("a row that is an enum")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, ColumnsError> {
        refuse("a row that is an enum")
    }
}

impl ser::SerializeStruct for Row<'_> {
    type Ok = ();
    type Error = ColumnsError;

    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), ColumnsError> {
        self.out.push((key.to_string(), v.serialize(Cell)?));
        Ok(())
    }
    fn end(self) -> Result<(), ColumnsError> {
        Ok(())
    }
}

/// A struct with a flattened field, as serde writes it: a map of field names to values (the
/// flattened struct's fields inline).
struct RowMap<'a> {
    out: &'a mut Vec<Column>,
    key: Option<String>,
}

impl ser::SerializeMap for RowMap<'_> {
    type Ok = ();
    type Error = ColumnsError;

    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), ColumnsError> {
        match key.serialize(Cell)? {
            Value::Text(k) => {
                self.key = Some(k);
                Ok(())
            }
            other => refuse(&format!("a column named {other:?}")),
        }
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), ColumnsError> {
        let key = self
            .key
            .take()
            .ok_or_else(|| ColumnsError("a value without a name".into()))?;
        self.out.push((key, v.serialize(Cell)?));
        Ok(())
    }
    fn end(self) -> Result<(), ColumnsError> {
        Ok(())
    }
}

impl ser::Serializer for Cell {
    type Ok = Value;
    type Error = ColumnsError;
    type SerializeSeq = Impossible<Value, ColumnsError>;
    type SerializeTuple = Impossible<Value, ColumnsError>;
    type SerializeTupleStruct = Impossible<Value, ColumnsError>;
    type SerializeTupleVariant = Impossible<Value, ColumnsError>;
    type SerializeMap = Impossible<Value, ColumnsError>;
    type SerializeStruct = Impossible<Value, ColumnsError>;
    type SerializeStructVariant = Impossible<Value, ColumnsError>;

    fn serialize_bool(self, v: bool) -> Result<Value, ColumnsError> {
        Ok(Value::Text(v.to_string()))
    }
    fn serialize_i8(self, v: i8) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_i16(self, v: i16) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_i32(self, v: i32) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_i64(self, v: i64) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u8(self, v: u8) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u16(self, v: u16) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u32(self, v: u32) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u64(self, v: u64) -> Result<Value, ColumnsError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_f32(self, v: f32) -> Result<Value, ColumnsError> {
        Ok(Value::Float(v.into()))
    }
    fn serialize_f64(self, v: f64) -> Result<Value, ColumnsError> {
        Ok(Value::Float(v))
    }
    fn serialize_char(self, v: char) -> Result<Value, ColumnsError> {
        Ok(Value::Text(v.to_string()))
    }
    fn serialize_str(self, v: &str) -> Result<Value, ColumnsError> {
        Ok(Value::Text(v.to_string()))
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<Value, ColumnsError> {
        refuse("bytes")
    }
    fn serialize_none(self) -> Result<Value, ColumnsError> {
        Ok(Value::Missing)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<Value, ColumnsError> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<Value, ColumnsError> {
        Ok(Value::Missing)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<Value, ColumnsError> {
        Ok(Value::Missing)
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<Value, ColumnsError> {
        Ok(Value::Text(variant.to_string()))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Value, ColumnsError> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Value, ColumnsError> {
        refuse("an enum with data")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, ColumnsError> {
        refuse("a sequence")
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, ColumnsError> {
        refuse("a tuple")
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, ColumnsError> {
        refuse("a tuple")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, ColumnsError> {
        refuse("an enum with data")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, ColumnsError> {
        refuse("a table")
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, ColumnsError> {
        refuse("a table")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, ColumnsError> {
        refuse("an enum with data")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{RunRow, Score};
    use crate::EndReason;

    fn row() -> RunRow {
        RunRow {
            experiment: 2,
            shape: "three-objects".into(),
            robots: 3,
            pos_rot_error: 2.0,
            movement_error: 0.175,
            seed: 7,
            tdt: "scaled-stepped".into(),
            score: Score {
                end: EndReason::CoverageReached,
                duration: 310.5,
                cov_raw: 1.0 / 3.0,
                cov_corrected: 0.25,
                gain_abs: 1.0 / 3.0 - 0.25,
                gain_pct: 25.0,
                pos_err_raw: Some(7.5),
                pos_err_corrected: None,
            },
        }
    }

    #[test]
    fn a_run_row_is_its_fields_in_order_with_the_score_inline() {
        let got = columns(&row()).unwrap();
        let names: Vec<&str> = got.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "experiment",
                "shape",
                "robots",
                "pos_rot_error",
                "movement_error",
                "seed",
                "tdt",
                "end",
                "duration",
                "cov_raw",
                "cov_corrected",
                "gain_abs",
                "gain_pct",
                "pos_err_raw",
                "pos_err_corrected",
            ]
        );
        let text: Vec<String> = got.iter().map(|(_, v)| v.csv_text()).collect();
        assert_eq!(
            text,
            [
                "2",
                "three-objects",
                "3",
                "2",
                "0.175",
                "7",
                "scaled-stepped",
                "coverage_reached",
                "310.5",
                "0.3333333333333333",
                "0.25",
                "0.08333333333333331",
                "25",
                "7.5",
                "",
            ]
        );
        assert_eq!(got[7].1, Value::Text("coverage_reached".into()));
        assert_eq!(got[14].1, Value::Missing);
    }

    #[test]
    fn a_value_that_is_not_a_plain_column_is_refused() {
        #[derive(serde::Serialize)]
        struct Nested {
            inner: Vec<u8>,
        }
        let e = columns(&Nested { inner: vec![1] }).unwrap_err();
        assert!(e.to_string().contains("sequence"), "{e}");
        assert!(columns(&5u8).is_err());
    }
}

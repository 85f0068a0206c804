//! Serde for an f64 that may be infinite or NaN (an R̂ of chains that never
//! meet, the acceptance of a mutation never proposed): JSON has no such
//! numbers, so they are written as the strings "inf", "-inf" and "nan" and
//! read back to the very same value. Use as `#[serde(with = "metro::nonfinite")]`.

use serde::{Deserialize, Deserializer, Serializer};

pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_str("nan")
    } else if *x > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Repr {
    Number(f64),
    Word(String),
}

pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    match Repr::deserialize(d)? {
        Repr::Number(x) => Ok(x),
        Repr::Word(w) => match w.as_str() {
            "nan" => Ok(f64::NAN),
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            _ => Err(serde::de::Error::custom(format!("not a number: {w:?}"))),
        },
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, Debug)]
    struct X(#[serde(with = "super")] f64);

    #[test]
    fn non_finite_values_survive_json() {
        for v in [f64::INFINITY, f64::NEG_INFINITY, 1.5, -0.0, 5e-324] {
            let t = serde_json::to_string(&X(v)).unwrap();
            let back: X = serde_json::from_str(&t).unwrap();
            assert_eq!(back.0.to_bits(), v.to_bits(), "{t}");
        }
        let t = serde_json::to_string(&X(f64::NAN)).unwrap();
        assert_eq!(t, "\"nan\"");
        assert!(serde_json::from_str::<X>(&t).unwrap().0.is_nan());
    }
}

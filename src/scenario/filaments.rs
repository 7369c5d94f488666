//! `[filament]` or several `[[filament]]` tables: the filaments of a scenario.

use std::ops::{Deref, DerefMut};

use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::Filament;

/// The filaments of a scenario: one `[filament]` table, or several `[[filament]]`
/// tables. It dereferences to the first, which is all there is of a one-filament
/// scenario (every key of a single `[filament]` reads as before); written back as it
/// was given, a table for one and an array of tables for several.
#[derive(Clone, Debug, PartialEq)]
pub struct Filaments(Vec<Filament>);

impl Filaments {
    /// One filament.
    pub fn one(filament: Filament) -> Self {
        Self(vec![filament])
    }

    /// Every filament, in order.
    pub fn all(&self) -> &[Filament] {
        &self.0
    }

    /// Every filament, in order, to change.
    pub fn all_mut(&mut self) -> &mut [Filament] {
        &mut self.0
    }

    /// How many there are.
    pub fn count(&self) -> usize {
        self.0.len()
    }

    /// The key prefix naming filament `k` in errors: `filament` for a single one,
    /// `filament[k]` among several.
    pub fn key(&self, k: usize) -> String {
        if self.0.len() == 1 {
            "filament".into()
        } else {
            format!("filament[{k}]")
        }
    }
}

impl Deref for Filaments {
    type Target = Filament;

    fn deref(&self) -> &Filament {
        &self.0[0]
    }
}

impl DerefMut for Filaments {
    fn deref_mut(&mut self) -> &mut Filament {
        &mut self.0[0]
    }
}

impl Serialize for Filaments {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self.0.as_slice() {
            [one] => one.serialize(serializer),
            many => many.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for Filaments {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct OneOrMany;

        impl<'de> Visitor<'de> for OneOrMany {
            type Value = Filaments;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a [filament] table or [[filament]] tables")
            }

            // Through the derived deserialisers, so that their errors (a missing or an
            // unknown key) come out as they are.
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Filaments, A::Error> {
                Filament::deserialize(MapAccessDeserializer::new(map)).map(Filaments::one)
            }

            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Filaments, A::Error> {
                let all = Vec::<Filament>::deserialize(SeqAccessDeserializer::new(seq))?;
                if all.is_empty() {
                    return Err(de::Error::custom("no [[filament]] tables"));
                }
                Ok(Filaments(all))
            }
        }

        deserializer.deserialize_any(OneOrMany)
    }
}

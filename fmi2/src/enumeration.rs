//! A unit's Rust enum as an FMI 2.0 enumeration. The enum declares its items once, next to its
//! variants ([`Enumeration::ITEMS`]); the description's `TypeDefinitions`, the check of a value
//! an importer sets and the parameter reference are all made from that table, so the FMU needs
//! no integer copy of the enum and no hand-written map from codes to variants.
//!
//! FMI 2.0 reads and writes an enumeration through fmi2GetInteger/fmi2SetInteger, by the
//! item's value; a value that is no item's is refused (fmi2Error) before anything changes.

use model_description::{EnumerationItem, EnumerationType};

/// One item: the variant, its name in the description (the word the scenario uses for it) and
/// what it means. Its value is the variant's [`Enumeration::value`].
#[derive(Debug, Clone, Copy)]
pub struct Item<E> {
    pub variant: E,
    pub name: &'static str,
    pub description: &'static str,
}

/// A Rust enum that is an FMI 2.0 enumeration type.
pub trait Enumeration: Copy + PartialEq + Send + Sync + 'static {
    /// The `SimpleType`'s name in `TypeDefinitions` (unique among the unit's types and
    /// variables).
    const NAME: &'static str;
    /// The `SimpleType`'s description.
    const DESCRIPTION: &'static str;
    /// Every variant, once, in the order the description lists them.
    const ITEMS: &'static [Item<Self>];

    /// The variant's item value: the enum's discriminant (`self as i32`), so the value is
    /// written where the variant is.
    fn value(self) -> i32;

    /// The variant whose item value is `value`.
    fn from_value(value: i32) -> Option<Self> {
        Self::ITEMS
            .iter()
            .find(|i| i.variant.value() == value)
            .map(|i| i.variant)
    }

    /// The type as the description declares it.
    fn declared_type() -> EnumerationType {
        EnumerationType {
            name: Self::NAME.to_string(),
            description: Self::DESCRIPTION.to_string(),
            items: Self::ITEMS
                .iter()
                .map(|i| EnumerationItem {
                    name: i.name.to_string(),
                    value: i.variant.value(),
                    description: i.description.to_string(),
                })
                .collect(),
        }
    }
}

/// An enumeration-valued field seen without its type: what a variable's accessor points at
/// (one accessor serves get, set and the description, as for the other types). Implemented for
/// every [`Enumeration`].
pub trait EnumValue: Send + Sync {
    /// The current variant's item value.
    fn value(&self) -> i32;
    /// Become the variant of item value `value`; `false` (and unchanged) if no item has it.
    fn set_value(&mut self, value: i32) -> bool;
    /// The type, with every item.
    fn enumeration_type(&self) -> EnumerationType;
}

impl<E: Enumeration> EnumValue for E {
    fn value(&self) -> i32 {
        Enumeration::value(*self)
    }
    fn set_value(&mut self, value: i32) -> bool {
        match E::from_value(value) {
            Some(variant) => {
                *self = variant;
                true
            }
            None => false,
        }
    }
    fn enumeration_type(&self) -> EnumerationType {
        E::declared_type()
    }
}

/// Why `value` cannot be set on the enumeration `variable` of type `ty`: names the variable, the
/// value and the items allowed.
pub fn refusal(variable: &str, value: i32, ty: &EnumerationType) -> String {
    format!(
        "'{variable}' = {value} is not an item of the enumeration {}; the items are {}",
        ty.name,
        ty.allowed()
    )
}

/// Declares a unit's enum and its FMI enumeration type in one place: each variant with its
/// item value (the discriminant), its item name — which is also its serde name, the word a
/// scenario and the unit's configuration use — and the item's description. It expands to the
/// enum (deriving `Debug, Clone, Copy, PartialEq, Eq` and serde's `Serialize, Deserialize`, with
/// each variant's `#[serde(rename)]` its item name) and its [`Enumeration`] impl, so the names
/// are written once. Attributes before the enum and before a variant are kept (docs,
/// `#[derive(Default)]` with `#[default]`, `#[serde(alias = "…")]`). The calling crate depends on
/// serde.
///
/// ```
/// fmi2::enumeration! {
///     /// Gearbox range.
///     #[derive(Default)]
///     pub enum Gear: "Gear", "Gearbox range" {
///         /// For torque.
///         #[default]
///         Low = 1 => "low", "For torque",
///         High = 4 => "high", "For speed",
///     }
/// }
/// use fmi2::Enumeration;
/// assert_eq!(Gear::ITEMS[1].name, "high");
/// assert_eq!(Gear::from_value(4), Some(Gear::High));
/// ```
#[macro_export]
macro_rules! enumeration {
    (
        $(#[$meta:meta])*
        $vis:vis enum $ty:ident: $name:literal, $description:literal {
            $(
                $(#[$variant_meta:meta])*
                $variant:ident = $value:literal => $item:literal, $item_description:literal
            ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        $vis enum $ty {
            $(
                $(#[$variant_meta])*
                #[serde(rename = $item)]
                $variant = $value,
            )+
        }

        impl $crate::Enumeration for $ty {
            const NAME: &'static str = $name;
            const DESCRIPTION: &'static str = $description;
            const ITEMS: &'static [$crate::enumeration::Item<Self>] = &[
                $(
                    $crate::enumeration::Item {
                        variant: $ty::$variant,
                        name: $item,
                        description: $item_description,
                    },
                )+
            ];
            fn value(self) -> i32 {
                self as i32
            }
        }
    };
}

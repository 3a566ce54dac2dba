//! A closed set of named choices, each with a name, a description and an `i32` value: the
//! items of an FMI Enumeration (the controller's `Mode`, the plant's `Integrator`, …), as
//! [`TableBuilder::enumeration`](crate::table::TableBuilder::enumeration) takes them and
//! [`stored_enum!`](crate::stored_enum!) stores them: [`choice!`](crate::choice!).

/// Declares an enum of named choices with the values 1, 2, …:
///
/// ```
/// fmi2_export::choice! {
///     /// How to go.
///     pub enum Gait {
///         /// Slowly.
///         Walk = 1, "walk", "one foot on the ground";
///         /// Fast.
///         Run = 2, "run", "both feet in the air at times";
///     }
/// }
/// assert_eq!(Gait::ALL, [Gait::Walk, Gait::Run]);
/// assert_eq!((Gait::Run.name(), i32::from(Gait::Run)), ("run", 2));
/// assert_eq!(Gait::try_from(1), Ok(Gait::Walk));
/// assert_eq!(Gait::try_from(3), Err(3));
/// ```
///
/// It has `ALL` (every choice, in the order of the values), `name()`, `description()`,
/// `From<E> for i32` and `TryFrom<i32>` (which gives the value back if it is no choice).
#[macro_export]
macro_rules! choice {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $(
                $(#[$vmeta:meta])*
                $variant:ident = $value:literal, $item:literal, $description:literal;
            )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(i32)]
        $vis enum $name {
            $($(#[$vmeta])* $variant = $value,)+
        }

        impl $name {
            /// Every choice, in the order of the values.
            pub const ALL: [Self; [$($value),+].len()] = [$(Self::$variant),+];

            /// The choice's name.
            pub fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $item,)+
                }
            }

            /// What the choice is.
            pub fn description(self) -> &'static str {
                match self {
                    $(Self::$variant => $description,)+
                }
            }
        }

        impl From<$name> for i32 {
            fn from(choice: $name) -> i32 {
                choice as i32
            }
        }

        impl TryFrom<i32> for $name {
            type Error = i32;
            /// The choice whose value is `value`, or `value` back.
            fn try_from(value: i32) -> Result<Self, i32> {
                Self::ALL.into_iter().find(|&c| c as i32 == value).ok_or(value)
            }
        }
    };
}

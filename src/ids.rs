//! Dense identifiers, the lowest layer with [`crate::units`]: every entity lives in a `Vec` and its id is
//! its position there. [`crate::model`] re-exports them.

macro_rules! dense_id {
    ($(#[$doc:meta])* $name:ident, $label:literal) => {
        $(#[$doc])*
        #[derive(
            Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, ::serde::Serialize, ::serde::Deserialize,
        )]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl $name {
            /// The position of the entity in its `Vec`.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                write!(f, concat!($label, " {}"), self.0)
            }
        }
    };
}

/// The same kind of id for the other layers' own keys (the simulator's links, agents, vehicles and
/// requests).
pub(crate) use dense_id;

dense_id!(
    /// A request (rider group), `r` in the paper.
    RequestId,
    "request"
);
dense_id!(
    /// A shared vehicle, `v` in the paper.
    VehicleId,
    "vehicle"
);
dense_id!(
    /// A node (intersection) of the road network.
    NodeId,
    "node"
);

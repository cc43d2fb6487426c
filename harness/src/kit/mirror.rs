//! A Rust struct that mirrors a WGSL struct (a uniform block, instance data): its size and
//! member offsets and where its WGSL twin lives, declared beside the type with `mirror!`. The
//! list of them is `crate::layouts::all()`, which the layout test checks against naga's layout
//! of the WGSL side, so a changed struct on either side fails a test instead of corrupting a
//! buffer.

/// One mirrored struct: the Rust type's size and member offsets, and where its WGSL twin lives.
#[derive(Debug, Clone)]
pub struct Mirror {
    pub rust: &'static str,
    /// The WGSL struct's name and the kit file that defines it.
    pub wgsl: &'static str,
    pub module: &'static str,
    pub size: usize,
    /// True where the WGSL struct is bound as a prefix of the Rust block (a caster binds the
    /// `CasterMaterial` head of the camera pass's material): only the offsets must match.
    pub prefix: bool,
    /// (WGSL member, offset of the Rust field that fills it).
    pub members: Vec<(&'static str, usize)>,
}

/// `mirror!(RustType => "WgslStruct" in "module.wgsl" { "wgsl_member": rust_field, ... })`;
/// `mirror!(prefix RustType => ...)` where the WGSL struct is bound as the block's head.
#[macro_export]
macro_rules! mirror {
    (prefix $ty:ty => $wgsl:literal in $module:literal { $($member:literal : $field:ident),* $(,)? }) => {
        $crate::kit::mirror::Mirror {
            prefix: true,
            ..$crate::mirror!($ty => $wgsl in $module { $($member: $field),* })
        }
    };
    ($ty:ty => $wgsl:literal in $module:literal { $($member:literal : $field:ident),* $(,)? }) => {
        $crate::kit::mirror::Mirror {
            rust: stringify!($ty),
            wgsl: $wgsl,
            module: $module,
            size: std::mem::size_of::<$ty>(),
            prefix: false,
            members: vec![$(($member, std::mem::offset_of!($ty, $field))),*],
        }
    };
}

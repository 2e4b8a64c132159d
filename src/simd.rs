//! Copies of a hot loop compiled for AVX-512F and AVX2, chosen at run time.
//!
//! The crate is built for the baseline x86-64 target, so that one binary runs on every
//! x86-64 CPU. Its few loops that gain from wider vectors (the gradient pass and the rate
//! scatters) get extra copies compiled with `#[target_feature]`, and a dispatcher picks
//! the widest copy the CPU supports. Every copy is the same source, with no
//! reassociation and no fused multiply-add, so all give bitwise the same results.

/// Defines `$vis unsafe fn $name<generics>(args) where bounds`: `$inner(args)` run through
/// a copy compiled for AVX-512F or AVX2 where the CPU has it and `$wanted` holds, else
/// the baseline one. `$wanted` may name the generics (a constant of a type parameter,
/// say); the attributes (docs, `#[inline]`) go on the dispatcher.
///
/// A macro rather than one dispatcher taking the loop as a closure: closures built
/// outside the `target_feature` copy measured +4 % instructions on Table 1's loops.
macro_rules! target_copies {
    (
        $(#[$attribute:meta])*
        $vis:vis fn $name:ident[$($generics:tt)*]($($arg:ident: $ty:ty),* $(,)?)
        where [$($bounds:tt)*]
        if $wanted:expr => $inner:ident
    ) => {
        $(#[$attribute])*
        $vis unsafe fn $name<$($generics)*>($($arg: $ty),*)
        where
            $($bounds)*
        {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2<$($generics)*>($($arg: $ty),*)
                where
                    $($bounds)*
                {
                    // SAFETY: forwarded.
                    unsafe { $inner($($arg),*) }
                }
                #[target_feature(enable = "avx512f")]
                unsafe fn avx512<$($generics)*>($($arg: $ty),*)
                where
                    $($bounds)*
                {
                    // SAFETY: forwarded.
                    unsafe { $inner($($arg),*) }
                }
                if $wanted && std::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has AVX-512F; the rest is forwarded.
                    unsafe { avx512($($arg),*) };
                    return;
                }
                if $wanted && std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2; the rest is forwarded.
                    unsafe { avx2($($arg),*) };
                    return;
                }
            }
            // SAFETY: forwarded.
            unsafe { $inner($($arg),*) }
        }
    };
}

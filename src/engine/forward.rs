//! One rate of a wrapper's equations forwarded to the wrapped ones.

/// Inside `impl PairEquation<T, D, $rate> for Wrapper<E, ..>` with a field `inner: E`:
/// the values, sums, pair terms and image terms of `E`'s rate `$rate`, so that only
/// `Rate` and `finish` are left to write (a sponge's damping, a moving source's
/// injection).
macro_rules! forward_to_inner {
    ($rate:ty) => {
        type Values = <E as $crate::engine::PairEquation<T, D, $rate>>::Values;
        type Sum = <E as $crate::engine::PairEquation<T, D, $rate>>::Sum;

        #[inline(always)]
        fn initialize(&self, particle: &$crate::engine::ParticleState<T, D>) -> Self::Values {
            $crate::engine::PairEquation::<T, D, $rate>::initialize(&self.inner, particle)
        }

        #[inline(always)]
        fn empty_sum(&self) -> Self::Sum {
            $crate::engine::PairEquation::<T, D, $rate>::empty_sum(&self.inner)
        }

        #[inline(always)]
        fn pair(
            &self,
            pair: &$crate::engine::Pair<T, D>,
            a: &Self::Values,
            b: &Self::Values,
            sum_i: &mut Self::Sum,
            sum_j: &mut Self::Sum,
        ) {
            $crate::engine::PairEquation::<T, D, $rate>::pair(&self.inner, pair, a, b, sum_i, sum_j)
        }

        #[inline(always)]
        fn has_images(&self) -> bool {
            $crate::engine::PairEquation::<T, D, $rate>::has_images(&self.inner)
        }

        #[inline(always)]
        fn image_values(
            &self,
            image: &$crate::engine::ParticleState<T, D>,
            original: &$crate::engine::ParticleState<T, D>,
            reflect: &dyn Fn([T; D]) -> [T; D],
        ) -> Self::Values {
            $crate::engine::PairEquation::<T, D, $rate>::image_values(
                &self.inner,
                image,
                original,
                reflect,
            )
        }

        #[inline(always)]
        fn add_images<K: $crate::kernel::Kernel<T, D>>(
            &self,
            context: &$crate::engine::RowContext<'_, T, D, K>,
            i: usize,
            values: &Self::Values,
            sum: &mut Self::Sum,
        ) -> u64 {
            $crate::engine::PairEquation::<T, D, $rate>::add_images(
                &self.inner,
                context,
                i,
                values,
                sum,
            )
        }
    };
}

pub(crate) use forward_to_inner;

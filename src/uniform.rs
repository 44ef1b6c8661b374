//! Uniform random numbers, injected into the sampler.
//!
//! Every draw the sampler takes goes through [`Uniform::next`], in POV-Ray's
//! draw order (docs/oracle.md §5, §6). Trials use [`Seeded`], a portable
//! seeded PRNG. Replay uses [`PovStream`], POV-Ray 3.7's fixed table of
//! 32768 mt19937 values (docs/povray-media.md §7.1).

use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, SeedableRng};

/// A source of uniform numbers in [0, 1).
pub trait Uniform {
    /// The next number in [0, 1).
    fn next(&mut self) -> f64;
}

impl<U: Uniform + ?Sized> Uniform for &mut U {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        (**self).next()
    }
}

/// A seeded, portable PRNG: Xoshiro256++ with 53-bit doubles.
#[derive(Clone, Debug)]
pub struct Seeded(Xoshiro256PlusPlus);

impl Seeded {
    /// A stream from a 64-bit seed.
    pub fn new(seed: u64) -> Self {
        Seeded(Xoshiro256PlusPlus::seed_from_u64(seed))
    }
}

impl Uniform for Seeded {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The number of entries in POV-Ray 3.7's media random table.
pub const POV_TABLE_LEN: usize = 32768;

/// POV-Ray 3.7's media random table: the first 32768 outputs of mt19937
/// with seed 5489, each divided by 2^32.
pub fn pov_table() -> &'static [f64; POV_TABLE_LEN] {
    static TABLE: std::sync::OnceLock<Box<[f64; POV_TABLE_LEN]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut mt = rand_mt::Mt::new(5489);
        let mut t = Box::new([0.0; POV_TABLE_LEN]);
        for v in t.iter_mut() {
            *v = mt.next_u32() as f64 / 4294967296.0;
        }
        t
    })
}

/// POV-Ray 3.7's media stream: the table read cyclically, with the read
/// position advanced before each read (the first draw is entry 1).
#[derive(Clone, Debug)]
pub struct PovStream {
    table: &'static [f64; POV_TABLE_LEN],
    position: usize,
    draws: u64,
}

impl Default for PovStream {
    fn default() -> Self {
        Self::new()
    }
}

impl PovStream {
    /// A stream at its start, as each POV-Ray render thread begins.
    pub fn new() -> Self {
        PovStream {
            table: pov_table(),
            position: 0,
            draws: 0,
        }
    }

    /// How many numbers have been drawn.
    pub fn draws(&self) -> u64 {
        self.draws
    }
}

impl Uniform for PovStream {
    #[inline(always)]
    fn next(&mut self) -> f64 {
        self.position = (self.position + 1) % POV_TABLE_LEN;
        self.draws += 1;
        self.table[self.position]
    }
}

/// POV-Ray 3.6's `FRAND()` resolution: k/32767 for a 15-bit k, so 0 and 1
/// are both possible. Maps a [0, 1) draw onto that grid.
#[inline(always)]
pub fn to_15bit_inclusive(u: f64) -> f64 {
    let k = (u * 32768.0) as u32;
    k.min(32767) as f64 / 32767.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pov_table_check_values() {
        // docs/oracle.md §5.
        let t = pov_table();
        assert_eq!(t[0], 0.8147236919030547);
        assert_eq!(t[1], 0.13547700410708785);
        assert_eq!(t[2], 0.9057919341139495);
        assert_eq!(t[3], 0.8350085897836834);
        assert_eq!(t[4096], 0.2489494727924466);
        assert_eq!(t[32767], 0.7522099206689745);
        let sum: f64 = t.iter().sum();
        assert!((sum - 16307.336500097532).abs() < 1e-8);
    }

    #[test]
    fn pov_stream_starts_at_entry_one_and_wraps() {
        let mut s = PovStream::new();
        assert_eq!(s.next(), pov_table()[1]);
        for _ in 0..32766 {
            s.next();
        }
        assert_eq!(s.next(), pov_table()[0]);
        assert_eq!(s.next(), pov_table()[1]);
    }

    #[test]
    fn fifteen_bit_grid_reaches_both_ends() {
        assert_eq!(to_15bit_inclusive(0.0), 0.0);
        assert_eq!(to_15bit_inclusive(0.999_999_999), 1.0);
    }
}

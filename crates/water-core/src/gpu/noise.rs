//! Small seeded value noise: deterministic across platforms (integer hashing).

/// Hash of a lattice point and seed to 0..1.
fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h =
        (x as u32).wrapping_mul(0x8da6_b343) ^ (y as u32).wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 16_777_215.0
}

fn smooth(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Value noise in -1..1, periodic with `period` lattice cells when `period > 0`.
pub fn value_noise(x: f32, y: f32, seed: u32, period: i32) -> f32 {
    let (xf, yf) = (x.floor(), y.floor());
    let (ix, iy) = (xf as i32, yf as i32);
    let (fx, fy) = (smooth(x - xf), smooth(y - yf));
    let wrap = |i: i32| if period > 0 { i.rem_euclid(period) } else { i };
    let h = |dx: i32, dy: i32| hash(wrap(ix + dx), wrap(iy + dy), seed);
    let a = h(0, 0) + (h(1, 0) - h(0, 0)) * fx;
    let b = h(0, 1) + (h(1, 1) - h(0, 1)) * fx;
    (a + (b - a) * fy) * 2.0 - 1.0
}

/// Fractal sum of `octaves` value noises, roughly in -1..1.
pub fn fbm(x: f32, y: f32, seed: u32, octaves: u32, period: i32) -> f32 {
    let (mut sum, mut amp, mut freq, mut norm) = (0.0, 1.0, 1.0, 0.0);
    for o in 0..octaves {
        let p = if period > 0 { period << o } else { 0 };
        sum += amp * value_noise(x * freq, y * freq, seed.wrapping_add(o * 101), p);
        norm += amp;
        amp *= 0.5;
        freq *= 2.0;
    }
    sum / norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_noise_tiles() {
        for (x, y) in [(0.3, 0.7), (2.5, 1.1), (3.9, 3.2)] {
            let a = fbm(x, y, 7, 4, 4);
            let b = fbm(x + 4.0, y + 4.0, 7, 4, 4);
            assert!((a - b).abs() < 1e-5);
        }
    }

    #[test]
    fn noise_is_seeded_and_bounded() {
        assert_eq!(fbm(1.3, 2.7, 1, 5, 0), fbm(1.3, 2.7, 1, 5, 0));
        assert_ne!(fbm(1.3, 2.7, 1, 5, 0), fbm(1.3, 2.7, 2, 5, 0));
        for i in 0..1000 {
            let v = fbm(i as f32 * 0.37, i as f32 * 0.11, 3, 5, 0);
            assert!((-1.0..=1.0).contains(&v));
        }
    }
}

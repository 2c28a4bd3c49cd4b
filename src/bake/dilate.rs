//! Dilation into the gutter: each pass gives every uncovered pixel the mean of its covered
//! 8-neighbours, so bilinear taps and bounce lookups near chart edges read covered values.

/// Dilates `image` (w × h) `passes` times; `covered` marks pixels with their own value.
pub fn dilate(image: &mut [[f32; 3]], covered: &[bool], w: usize, h: usize, passes: usize) {
    let mut have = covered.to_vec();
    for _ in 0..passes {
        let mut next = have.clone();
        let mut out = image.to_vec();
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if have[i] {
                    continue;
                }
                let (mut sum, mut n) = ([0.0f32; 3], 0);
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                        if xx < 0 || yy < 0 || xx >= w as i64 || yy >= h as i64 {
                            continue;
                        }
                        let j = yy as usize * w + xx as usize;
                        if have[j] {
                            for c in 0..3 {
                                sum[c] += image[j][c];
                            }
                            n += 1;
                        }
                    }
                }
                if n > 0 {
                    out[i] = sum.map(|s| s / n as f32);
                    next[i] = true;
                }
            }
        }
        image.copy_from_slice(&out);
        have = next;
    }
}

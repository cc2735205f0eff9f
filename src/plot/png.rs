//! PNG files of the plots: 8-bit RGB pixels encoded with a palette, the same bytes on every
//! machine.

/// Encodes 8-bit RGB pixels as a PNG. Plots have few colours: when there are more than 256, the
/// 255 most frequent are kept exactly and the rest mapped to the nearest of them, and the image
/// is written with a palette — a fifth of the size of RGB, and the same bytes on every machine.
///
/// Deflate at zlib's default level with no row filter: on these plots that is 3 times faster
/// than the best level with the `Sub` filter, and 4–12% smaller (a palette image's indices do
/// not predict from their neighbours' the way intensities do). `cargo bench --bench core --
/// plot/png` measures it.
///
/// # Errors
/// A message when the encoder fails.
pub fn encode_png(rgb: &[u8], w: u32, h: u32) -> std::result::Result<Vec<u8>, String> {
    use std::collections::HashMap;
    // A colour as one number, 0xRRGGBB: its order is that of the [r, g, b] bytes.
    let key = |p: &[u8]| u32::from(p[0]) << 16 | u32::from(p[1]) << 8 | u32::from(p[2]);
    let bytes = |c: u32| [(c >> 16) as u8, (c >> 8) as u8, c as u8];
    // Runs of one colour are the rule in plots: count them as runs, look each up once.
    let mut counts: HashMap<u32, u64, ColourHash> = HashMap::default();
    let mut run: Option<(u32, u64)> = None;
    for p in rgb.chunks_exact(3) {
        let c = key(p);
        match &mut run {
            Some((rc, n)) if *rc == c => *n += 1,
            _ => {
                if let Some((rc, n)) = run.replace((c, 1)) {
                    *counts.entry(rc).or_default() += n;
                }
            }
        }
    }
    if let Some((rc, n)) = run {
        *counts.entry(rc).or_default() += n;
    }
    let mut colors: Vec<(u32, u64)> = counts.into_iter().collect();
    colors.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let palette: Vec<[u8; 3]> = colors.iter().take(256).map(|c| bytes(c.0)).collect();
    let nearest = |c: [u8; 3]| -> u8 {
        let d = |p: &[u8; 3]| (0..3).map(|k| (i32::from(p[k]) - i32::from(c[k])).pow(2)).sum::<i32>();
        let (i, _) = palette.iter().enumerate().min_by_key(|(i, p)| (d(p), *i)).expect("a palette");
        i as u8
    };
    // A colour of the palette is its own nearest (the palette's colours are distinct).
    let index: HashMap<u32, u8, ColourHash> = colors
        .iter()
        .enumerate()
        .map(|(i, c)| (c.0, if i < palette.len() { i as u8 } else { nearest(bytes(c.0)) }))
        .collect();
    let mut last: Option<(u32, u8)> = None;
    let pixels: Vec<u8> = rgb
        .chunks_exact(3)
        .map(|p| {
            let c = key(p);
            match last {
                Some((lc, i)) if lc == c => i,
                _ => {
                    let i = index[&c];
                    last = Some((c, i));
                    i
                }
            }
        })
        .collect();
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette(palette.iter().flatten().copied().collect::<Vec<u8>>());
        enc.set_compression(png::Compression::Default);
        enc.set_filter(png::FilterType::NoFilter);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(&pixels).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// A hasher for 0xRRGGBB colours (the default SipHash costs more than the rest of the palette
/// work): one multiply, folded so that the table's bucket bits see every channel.
#[derive(Clone, Copy, Default)]
struct ColourHash;

impl std::hash::BuildHasher for ColourHash {
    type Hasher = ColourHasher;
    fn build_hasher(&self) -> ColourHasher {
        ColourHasher(0)
    }
}

struct ColourHasher(u64);

impl std::hash::Hasher for ColourHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u32(u32::from(b));
        }
    }

    fn write_u32(&mut self, n: u32) {
        self.0 = (self.0 ^ u64::from(n)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }

    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }
}

#!/usr/bin/python3
"""Procedural, seamlessly tiling textures for the MuJoCo scenes (run with /usr/bin/python3).

Every texture is 256x256 and periodic (noise is filtered white noise in the Fourier domain,
shapes wrap around), so `texrepeat` tiles it without seams. The mix of octaves gives image
gradients at every scale a camera 0.3-20 m away resolves, which photometric alignment needs.
Only numpy and zlib: the PNG writer is below. Deterministic: fixed seeds.

    /usr/bin/python3 scenes/tools/gen_textures.py [out_dir]   # default: scenes/textures
"""
import os
import struct
import sys
import zlib

import numpy as np

N = 256


def write_png(path, img):
    """8-bit grayscale (HxW) or RGB (HxWx3) PNG, filter type 'Up' per row (smaller files)."""
    img = np.ascontiguousarray(np.clip(img, 0, 255).astype(np.uint8))
    h, w = img.shape[:2]
    color_type = 0 if img.ndim == 2 else 2
    flat = img.reshape(h, -1).astype(np.int16)
    up = np.vstack([flat[:1], (flat[1:] - flat[:-1]) % 256]).astype(np.uint8)
    raw = b"".join(bytes([0 if y == 0 else 2]) + up[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return (struct.pack(">I", len(data)) + tag + data +
                struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def normalize(a):
    a = a - a.min()
    return a / max(a.max(), 1e-12)


def fbm(rng, beta=1.0, fmin=1.0, fmax=None):
    """Periodic 1/f^beta noise in [0,1] with frequencies (cycles per tile) in [fmin, fmax]."""
    fx = np.fft.fftfreq(N) * N
    f = np.hypot(*np.meshgrid(fx, fx))
    amp = np.zeros_like(f)
    band = f >= fmin
    if fmax is not None:
        band &= f <= fmax
    amp[band] = f[band] ** (-beta)
    spec = np.fft.fft2(rng.standard_normal((N, N))) * amp
    return normalize(np.real(np.fft.ifft2(spec)))


def blobs(rng, count, r_min, r_max):
    """Sum of periodic Gaussian blobs with random signs, radii in pixels, in [0,1]."""
    y, x = np.mgrid[0:N, 0:N].astype(float)
    out = np.zeros((N, N))
    for _ in range(count):
        cx, cy = rng.uniform(0, N, 2)
        r = np.exp(rng.uniform(np.log(r_min), np.log(r_max)))
        dx = (x - cx + N / 2) % N - N / 2
        dy = (y - cy + N / 2) % N - N / 2
        out += rng.choice([-1.0, 1.0]) * np.exp(-(dx * dx + dy * dy) / (2 * r * r))
    return normalize(out)


def stretch(a, lo=0.0, hi=1.0):
    """Maps the 2nd..98th percentile of a to [lo, hi] (clipped): uniform contrast per texture."""
    p2, p98 = np.percentile(a, [2, 98])
    return lo + (hi - lo) * np.clip((a - p2) / max(p98 - p2, 1e-12), 0, 1)


def tint(gray, c0, c1):
    """Maps gray in [0,1] to a colour ramp c0 -> c1 (RGB 0-255)."""
    c0, c1 = np.asarray(c0, float), np.asarray(c1, float)
    return gray[..., None] * (c1 - c0) + c0


def bricks(rng, rows, cols, mortar, colors, jitter):
    """Running-bond bricks: (value per pixel in [0,1] for mortar mask, per-brick RGB)."""
    y, x = np.mgrid[0:N, 0:N]
    h, w = N // rows, N // cols
    row = y // h
    xs = (x + (row % 2) * (w // 2)) % N
    col = xs // w
    in_mortar = ((y % h) < mortar) | ((xs % w) < mortar)
    brick_id = row * cols + col
    base = np.asarray(colors, float)[rng.integers(0, len(colors), rows * cols)]
    base *= rng.uniform(1 - jitter, 1 + jitter, (rows * cols, 1))
    return in_mortar, base[brick_id]


def make_all(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(20240611)
    tex = {}

    # Concrete: broad stains + mid-scale mottling + fine grain (gray).
    tex["concrete"] = 255 * stretch(0.35 * fbm(rng, 1.2) + 0.3 * blobs(rng, 150, 2, 20) +
                                    0.35 * fbm(rng, 0.3, 30), 0.1, 0.9)

    # Plaster with colour blobs at several scales (RGB): walls of rooms and corridor.
    g = 0.35 * blobs(rng, 300, 1.5, 25) + 0.2 * fbm(rng, 1.0) + 0.45 * fbm(rng, 0.1, 24)
    tex["plaster_blobs"] = tint(stretch(g), (50, 70, 110), (245, 235, 205)) * \
        (0.75 + 0.5 * blobs(rng, 60, 4, 25))[..., None]

    # Bricks (RGB): 8 courses x 4 bricks per tile, grain and soot on top.
    mortar, base = bricks(rng, 8, 4, 3, [(160, 70, 50), (140, 60, 45), (180, 95, 60),
                                          (120, 55, 50)], 0.18)
    grain = 0.7 + 0.6 * fbm(rng, 0.6, 8)
    img = base * grain[..., None]
    img[mortar] = 200 * (0.8 + 0.4 * fbm(rng, 0.5, 10))[mortar][..., None]
    tex["brick"] = img * (0.75 + 0.4 * fbm(rng, 1.5))[..., None]

    # Floor tiles (RGB): 4x4 tiles of random tint, grout, speckles (not a plain checker).
    y, x = np.mgrid[0:N, 0:N]
    tile_id = (y // 64) * 4 + x // 64
    tints = rng.uniform(0.55, 1.0, (16, 3)) * np.array([230, 215, 190])
    speck = 0.5 + 0.4 * stretch(fbm(rng, 0.3, 12)) + 0.4 * blobs(rng, 400, 1, 4)
    img = tints[tile_id] * speck[..., None]
    grout = ((y % 64) < 3) | ((x % 64) < 3)
    img[grout] = 60
    tex["floor_tiles"] = img

    # Marble (RGB): turbulent veins for the cupola floor and columns.
    turb = fbm(rng, 1.3)
    veins = 0.5 + 0.5 * np.sin(2 * np.pi * (2 * x / N + 4 * turb))
    tex["marble"] = tint(normalize(0.6 * veins + 0.4 * fbm(rng, 0.7, 4)),
                         (90, 85, 80), (240, 236, 228))

    # Stone blocks (gray): irregular ashlar courses for the hall's round wall and dome.
    mortar, base = bricks(rng, 4, 2, 4, [(150,), (120,), (180,), (100,)], 0.15)
    img = base[..., 0] * (0.55 + 0.9 * stretch(0.5 * fbm(rng, 0.9, 2) + 0.5 * fbm(rng, 0.2, 20)))
    img[mortar] = 60
    tex["stone_blocks"] = img * (0.7 + 0.5 * blobs(rng, 200, 2, 10))

    # Gravel (gray): dense small pebbles over mid-scale variation (ground clutter, paths).
    tex["gravel"] = 255 * (0.55 * blobs(rng, 900, 1.5, 5) + 0.3 * fbm(rng, 1.0) +
                           0.15 * fbm(rng, 0.1, 60))

    # Dirt (RGB): brown ground at three scales + tyre-track-like smears.
    g = 0.45 * fbm(rng, 1.4) + 0.35 * blobs(rng, 300, 2, 14) + 0.2 * fbm(rng, 0.2, 40)
    tex["dirt"] = tint(stretch(g), (50, 38, 25), (210, 180, 140))

    # Container steel (RGB): corrugation, rust patches, scratches.
    corr = 0.5 + 0.5 * np.sin(2 * np.pi * 16 * x / N)
    rust = blobs(rng, 70, 3, 30)
    paint = np.array([40, 90, 140], float)
    rust_c = np.array([140, 70, 30], float)
    w = np.clip((rust - 0.55) * 4, 0, 1)[..., None]
    img = ((1 - w) * paint + w * rust_c) * (0.55 + 0.25 * corr + 0.5 * fbm(rng, 0.3, 10))[..., None]
    for _ in range(12):  # stencil marks and dents: horizontal structure across the corrugation
        cx, cy = rng.integers(0, N, 2)
        dx = (x - cx + N // 2) % N - N // 2
        dy = (y - cy + N // 2) % N - N // 2
        img[(np.abs(dx) < rng.integers(8, 30)) & (np.abs(dy) < rng.integers(2, 6))] = 230
    tex["container"] = img

    # Wood (RGB): grain along x with knots, for planks and pallets.
    knots = blobs(rng, 25, 2, 8)
    grain = 0.5 + 0.5 * np.sin(2 * np.pi * (10 * y / N + 3 * fbm(rng, 1.5) + 2 * knots))
    tex["wood"] = tint(normalize(0.6 * grain + 0.4 * fbm(rng, 0.3, 20)), (90, 55, 25),
                       (215, 170, 110))

    # Posters / signage (RGB): random coloured rectangles and discs on a noisy ground.
    img = tint(fbm(rng, 1.0), (120, 120, 120), (200, 200, 200))
    for _ in range(40):
        c = rng.uniform(20, 240, 3)
        cx, cy = rng.integers(0, N, 2)
        r = rng.integers(6, 40)
        dx = (x - cx + N // 2) % N - N // 2
        dy = (y - cy + N // 2) % N - N // 2
        m = (np.abs(dx) < r) & (np.abs(dy) < rng.integers(6, 40)) if rng.random() < 0.5 \
            else dx * dx + dy * dy < r * r
        img[m] = c
    # Print grain inside every shape, so no region is flat.
    tex["posters"] = img * (0.65 + 0.5 * stretch(fbm(rng, 0.4, 12) + 0.5 * blobs(rng, 300, 1, 3)))[..., None]

    for name, img in tex.items():
        write_png(os.path.join(out_dir, name + ".png"), img)
    return tex


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    make_all(sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "textures"))

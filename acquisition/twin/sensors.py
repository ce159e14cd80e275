"""Sensor models of the twin: what a structured-light RGB-D camera does to a perfect image.

NumPy only; :mod:`acquisition.twin.rig` renders the perfect image, this module degrades it
the way the Asus Xtion Pro (a PrimeSense design like the Kinect v1) does:

* axial noise growing with distance, sigma(z) = a + b (z - z0)^2 (Nguyen, Izadi and Lovell
  2012, eq. 2, measured on the Kinect for surfaces at 10-60 degrees to the optical axis);
* quantisation in disparity, since the sensor measures disparity d = f * B / z in 1/8 pixel
  steps and depth resolution therefore falls off with z^2 (Khoshelham and Elberink 2012);
* no return outside the working range.

An active stereo camera (Intel RealSense D400) is modelled too: RMS error z^2 * subpixel /
(f * baseline) from Intel's D400 datasheet, depth reported in whole depth units (1 mm).
"""

from __future__ import annotations

import numpy as np

from rocs.config import DepthNoiseConfig, StereoDepthNoiseConfig


def depth_sigma(z: np.ndarray, noise: DepthNoiseConfig) -> np.ndarray:
    """Axial standard deviation of a depth reading.

    Args:
        z: true depth along the optical axis, metres, any shape.
        noise: the noise model.

    Returns:
        Standard deviation in metres, same shape as ``z``.
    """
    # In place on one copy: degrade_depth works on full images and reuses this buffer.
    sigma = np.array(z, dtype=np.float64)
    sigma -= noise.z0
    np.square(sigma, out=sigma)
    sigma *= noise.b
    sigma += noise.a
    return sigma


def degrade_depth(depth: np.ndarray, fx: float, noise: DepthNoiseConfig | StereoDepthNoiseConfig, rng: np.random.Generator) -> np.ndarray:
    """Apply axial noise, quantisation and the working range to a true depth image.

    Args:
        depth: true depth along the optical axis, shape (h, w), metres; 0 = no surface.
        fx: focal length, pixels (disparity is measured along the image rows).
        noise: the noise model.
        rng: the capture's random generator.

    Returns:
        Sensed depth, shape (h, w), float32 metres, 0 where the sensor returns nothing.
    """
    if isinstance(noise, StereoDepthNoiseConfig):
        return _degrade_stereo(depth, fx, noise, rng)
    # In place, on two full-size buffers: the same operations on the same operands as
    # noisy = z + n * sigma(z), d = round(fb / noisy * s) / s, out = fb / d, where valid.
    z = np.asarray(depth, dtype=np.float64)
    valid = z >= noise.min_range
    valid &= z <= noise.max_range
    sigma = depth_sigma(z, noise)
    noisy = rng.standard_normal(z.shape)
    noisy *= sigma
    noisy += z
    fb = fx * noise.baseline
    returned = valid & (noisy > 0)
    disparity = sigma  # reused
    np.divide(fb, noisy, out=disparity, where=returned)
    disparity[~returned] = fb  # fb / 1.0: a pixel without a return gets the disparity of 1 m
    disparity *= noise.subpixel
    np.round(disparity, out=disparity)
    disparity /= noise.subpixel
    valid &= disparity > 0
    np.maximum(disparity, 1e-9, out=disparity)
    out = np.divide(fb, disparity, out=noisy)
    out[~valid] = 0.0
    return out.astype(np.float32)


def stereo_sigma(z: np.ndarray, fx: float, noise: StereoDepthNoiseConfig) -> np.ndarray:
    """RMS depth error of an active stereo camera, z^2 * subpixel / (f * baseline).

    Args:
        z: true depth, metres, any shape.
        fx: the depth image's focal length, pixels.
        noise: the noise model.

    Returns:
        Standard deviation in metres, same shape as ``z``.
    """
    return z**2 * noise.subpixel / (fx * noise.baseline)


def _degrade_stereo(depth: np.ndarray, fx: float, noise: StereoDepthNoiseConfig, rng: np.random.Generator) -> np.ndarray:
    z = depth.astype(np.float64)
    valid = (z >= noise.min_range) & (z <= noise.max_range)
    noisy = z + rng.standard_normal(z.shape) * stereo_sigma(z, fx, noise)
    quantised = np.round(noisy / noise.depth_unit) * noise.depth_unit
    return np.where(valid & (quantised > 0), quantised, 0.0).astype(np.float32)


def degrade_rgb(rgb: np.ndarray, noise: DepthNoiseConfig, rng: np.random.Generator) -> np.ndarray:
    """Add Gaussian colour noise.

    Args:
        rgb: shape (h, w, 3), uint8.
        noise: ``rgb_sigma`` is the standard deviation in grey levels.
        rng: the capture's random generator.

    Returns:
        Shape (h, w, 3), uint8.
    """
    if noise.rgb_sigma <= 0:
        return rgb.copy()
    # In place: rgb + n * sigma, rounded and clipped, as float32 (uint8 converts exactly).
    noisy = rng.standard_normal(rgb.shape, dtype=np.float32)
    noisy *= noise.rgb_sigma
    noisy += rgb
    np.rint(noisy, out=noisy)
    np.clip(noisy, 0, 255, out=noisy)
    return noisy.astype(np.uint8)


def quantise_mass(kilograms: float, resolution: float) -> float:
    """A scale reading at its resolution (a kitchen scale shows whole grams).

    Args:
        kilograms: the load, kg.
        resolution: display step, kg.

    Returns:
        The displayed value, kg.
    """
    return float(np.round(kilograms / resolution) * resolution)

"""A camera's frames written as an MP4 file with PyAV (imported only when a video is written).

Two qualities (``VIDEO_QUALITIES``):

* ``lossless`` (the default): H.264 in RGB (``libx264rgb``, quantiser 0):
  every decoded pixel equals the camera's. Such files play in ffmpeg-based
  players and decode in LeRobot's readers, not in web browsers.
* ``compact``: H.264 in YUV 4:2:0 (``libx264``, CRF 23), what browsers and
  LeRobot's dataset viewer play; pixels differ from the camera's by the
  compression (a few levels in 255).

Frame k is shown from k / fps on, as the data's timestamps say.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Dict, Iterable, Tuple

import numpy as np

VIDEO_QUALITIES = ('lossless', 'compact')
_SETTINGS = {
    'lossless': ('libx264rgb', 'rgb24', {'qp': '0', 'preset': 'veryfast'}),
    'compact': ('libx264', 'yuv420p', {'crf': '23', 'preset': 'veryfast'}),
}
KEYFRAME_INTERVAL = 10  # frames: a read at any time decodes at most this many
# For the statistics, every n-th pixel of every n-th row of every frame.
STATS_STRIDE = 4


@dataclass
class VideoResult:
    frames: int
    info: Dict[str, object]   # the feature's ``info`` in info.json
    pixels: np.ndarray        # a sample of the frames' pixels (count, 3), for the statistics


def check_encoder() -> None:
    """Raise RuntimeError when PyAV or its H.264 encoders are missing."""
    try:
        import av
    except ImportError as error:
        raise RuntimeError(f'writing videos needs PyAV (pip install -r requirements.txt): {error}') from None
    for codec, _, _ in _SETTINGS.values():
        try:
            av.codec.Codec(codec, 'w')
        except Exception as error:  # PyAV raises its own UnknownCodecError
            raise RuntimeError(f'PyAV has no {codec} encoder: {error}') from None


def write_video(path: str, frames: Iterable[np.ndarray], fps: int, shape: Tuple[int, int, int],
                quality: str = 'lossless') -> VideoResult:
    """Encode ``frames`` ((height, width, 3) uint8 RGB, in order) into ``path``."""
    import av
    if quality not in _SETTINGS:
        raise ValueError(f'video quality must be one of {", ".join(VIDEO_QUALITIES)}, got {quality!r}')
    codec, pixel_format, options = _SETTINGS[quality]
    height, width = int(shape[0]), int(shape[1])
    if quality == 'compact' and (height % 2 or width % 2):
        raise ValueError(f'compact video needs an even width and height, not {width}x{height}')
    count = 0
    samples = []
    with av.open(path, 'w') as container:
        stream = container.add_stream(codec, rate=Fraction(int(fps), 1))
        stream.width, stream.height, stream.pix_fmt = width, height, pixel_format
        stream.time_base = Fraction(1, int(fps))
        stream.options = dict(options, g=str(KEYFRAME_INTERVAL))
        for pixels in frames:
            pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
            if pixels.shape != (height, width, 3):
                raise ValueError(f'frame {count} is {pixels.shape}, the video {height}x{width}x3')
            frame = av.VideoFrame.from_ndarray(pixels, format='rgb24')
            frame.pts = count
            for packet in stream.encode(frame):
                container.mux(packet)
            samples.append(pixels[::STATS_STRIDE, ::STATS_STRIDE].reshape(-1, 3))
            count += 1
        for packet in stream.encode():
            container.mux(packet)
    with av.open(path) as written:
        video = written.streams.video[0]
        info = {'video.height': video.height, 'video.width': video.width,
                'video.codec': video.codec_context.name if video.codec_context.name != 'libx264rgb' else 'h264',
                'video.pix_fmt': video.codec_context.pix_fmt, 'video.is_depth_map': False,
                'video.fps': int(fps), 'video.channels': 3, 'has_audio': False}
    pixels = np.concatenate(samples) if samples else np.zeros((0, 3), dtype=np.uint8)
    return VideoResult(count, info, pixels)

"""lfd_actions.export.video: frames written as MP4 read back by PyAV, pixel for pixel when lossless."""
import numpy as np
import pytest

av = pytest.importorskip('av', reason='PyAV is in requirements.txt (it writes the camera videos)')

from lfd_actions.export.video import write_video  # noqa: E402


def frames(count=12, height=24, width=32, seed=0):
    rng = np.random.default_rng(seed)
    images = rng.integers(0, 256, (count, height, width, 3), dtype=np.uint8)
    images[:, :8] = rng.integers(0, 256, 3, dtype=np.uint8)  # flat areas, as a camera sees too
    return images


def decoded(path):
    with av.open(path) as container:
        stream = container.streams.video[0]
        return [(f.pts * stream.time_base, f.to_ndarray(format='rgb24')) for f in container.decode(stream)]


def test_lossless_video_gives_every_pixel_back_at_its_time(tmp_path):
    images = frames()
    path = str(tmp_path / 'v.mp4')
    result = write_video(path, iter(images), 10, images.shape[1:])
    assert result.frames == 12 and result.info['video.codec'] == 'h264' and result.info['video.fps'] == 10
    back = decoded(path)
    assert [float(t) for t, _ in back] == [k / 10 for k in range(12)]
    assert all(np.array_equal(a, b) for (_, a), b in zip(back, images))
    assert result.pixels.shape[1] == 3 and result.pixels.dtype == np.uint8


def test_compact_video_is_close(tmp_path):
    images = np.repeat(np.linspace(0, 255, 32, dtype=np.uint8)[None, None, :, None], 24, axis=1)
    images = np.repeat(np.repeat(images, 3, axis=3), 6, axis=0)
    path = str(tmp_path / 'c.mp4')
    result = write_video(path, iter(images), 30, images.shape[1:], 'compact')
    assert result.info['video.pix_fmt'] == 'yuv420p'
    back = decoded(path)
    assert len(back) == 6
    assert max(np.abs(a.astype(int) - b).mean() for (_, a), b in zip(back, images)) < 3.0


def test_frames_of_another_size_are_refused(tmp_path):
    images = frames(count=2)
    with pytest.raises(ValueError, match='frame 1'):
        write_video(str(tmp_path / 'v.mp4'), iter([images[0], images[1][:, :-2]]), 10, images.shape[1:])
    with pytest.raises(ValueError, match='even'):
        write_video(str(tmp_path / 'o.mp4'), iter(frames(height=23)), 10, (23, 32, 3), 'compact')

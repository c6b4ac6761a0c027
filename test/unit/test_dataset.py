"""Dataset I/O: the original CSV format, bad lines, labels and crash safety."""
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from helpers import line_of, random_demonstration
from lfd_actions.dataset import (
    Dataset, DatasetError, Demonstration, append_demonstration, format_demonstration,
    parse_line, read_dataset, validate_label, write_dataset)

SAMPLE = ['1481581556.626327166', '-1.42065', '0', '9.11013e+14', '-1.43027', '0', '1.58222e-16',
          '0.567874', '0', '-7.14151e+18', '-0.740178', '0', '4.59149e-41', '1.8326', '0',
          '-7.14152e+18', '2.75603', '0', '4.59149e-41', '1.00884', '0', '0', '1.00884', '0', '0',
          '0.26473', '-0.251264', '0.391988', '0.614443', '0.338527', '0.388112', '0.597686']


def test_parse_line_reads_samples_and_label():
    demo = parse_line(line_of(SAMPLE * 3, 'lift') + '\n', 'file.csv', 7)
    assert len(demo) == 3
    assert demo.label == 'lift'
    assert demo.source == 'file.csv:7'
    assert demo.times[0] == pytest.approx(1481581556.626327166)
    assert demo.joint_positions[0, 0] == pytest.approx(-1.42065)
    assert demo.tool_orientations[0, 3] == pytest.approx(0.597686)


def test_parse_line_accepts_empty_label_and_missing_label_field():
    assert parse_line(line_of(SAMPLE, '')).label == ''
    assert parse_line(','.join(SAMPLE)).label == ''


@pytest.mark.parametrize('text, written', [
    (line_of(SAMPLE, 'lift'), line_of(SAMPLE, 'lift')),
    (line_of(SAMPLE * 2, ''), line_of(SAMPLE * 2, '')),
    # a line without a label field is written with its (empty) label field
    (','.join(SAMPLE), line_of(SAMPLE, '')),
])
def test_round_trip_keeps_the_numbers_as_written(tmp_path, text, written):
    path = tmp_path / 'in.csv'
    path.write_text(text + '\n')
    demo = read_dataset(str(path)).demonstrations[0]
    out = tmp_path / 'out.csv'
    write_dataset(str(out), [demo])
    assert out.read_text() == written + '\n'


def test_round_trip_of_new_numbers_is_exact(tmp_path):
    rng = np.random.default_rng(3)
    demo = random_demonstration(rng, n=5, label='push')
    path = tmp_path / 'new.csv'
    write_dataset(str(path), [demo])
    again = read_dataset(str(path), strict=True).demonstrations[0]
    assert np.array_equal(again.samples, demo.samples)
    assert again.label == 'push'


def test_numbers_are_read_as_python_reads_them():
    # Spellings float() accepts, read to the same bits (numpy reads the line).
    spellings = [' 1.5', '1_0', '+2', '.5', '1e-41', '-7.14152e+18', '0.1', '\t3 ']
    fields = SAMPLE[:]
    fields[1:1 + len(spellings)] = spellings
    demo = parse_line(line_of(fields, 'lift'))
    expected = np.array([float(v) for v in fields])
    assert demo.samples.shape == (1, 32)
    assert demo.samples[0].tobytes() == expected.tobytes()


@pytest.mark.parametrize('text, reason', [
    ('', 'empty line'),
    ('   ', 'empty line'),
    (line_of(SAMPLE[:-1], 'lift'), 'not a multiple of 32'),
    (line_of(SAMPLE[:5] + ['abc'] + SAMPLE[6:], 'lift'), r"field 6 \('abc'\) is not a number"),
    (line_of(SAMPLE[:3] + ['nan'] + SAMPLE[4:], 'lift'), r"field 4 \('nan'\) is not finite"),
    (line_of(SAMPLE[:3] + ['inf'] + SAMPLE[4:], 'lift'), 'is not finite'),
])
def test_malformed_lines_name_file_and_line(text, reason):
    with pytest.raises(DatasetError, match=r'^data\.csv:12: .*' + reason) as caught:
        parse_line(text, 'data.csv', 12)
    assert caught.value.path == 'data.csv'
    assert caught.value.line == 12


def test_bad_lines_are_skipped_by_default_and_refused_when_strict(tmp_path):
    path = tmp_path / 'mixed.csv'
    path.write_text('\n'.join([line_of(SAMPLE, 'lift'), line_of(SAMPLE[:-3], 'push'),
                               line_of(SAMPLE * 2, 'sweep'), '']) + '\n')
    dataset = read_dataset(str(path))
    assert [d.label for d in dataset] == ['lift', 'sweep']
    assert [(p.line, p.path) for p in dataset.problems] == [(2, str(path)), (4, str(path))]
    with pytest.raises(DatasetError, match=r'mixed\.csv:2: '):
        read_dataset(str(path), strict=True)


def test_missing_and_unreadable_files_raise_dataset_error(tmp_path):
    with pytest.raises(DatasetError, match='no such file'):
        read_dataset(str(tmp_path / 'absent.csv'))
    with pytest.raises(DatasetError, match='is a directory'):
        read_dataset(str(tmp_path))
    binary = tmp_path / 'binary.csv'
    binary.write_bytes(b'\xff\xfe\x00\x81')
    with pytest.raises(DatasetError, match='not a text file'):
        read_dataset(str(binary))


@pytest.mark.parametrize('label', ['a,b', 'two\nlines', 'cr\r', ' padded', 'two words', 'tab\there', '\x00'])
def test_labels_that_would_corrupt_the_file_are_refused(label):
    with pytest.raises(ValueError, match='not a single token'):
        validate_label(label)
    demo = random_demonstration(np.random.default_rng(0), n=2, label='lift')
    demo.label = label
    with pytest.raises(ValueError, match='not a single token'):
        format_demonstration(demo)


@pytest.mark.parametrize('label', ['lift', 'pick_up', 'grasp|lift|sweep', 'Tür-öffnen', ''])
def test_single_token_labels_are_accepted(label):
    assert validate_label(label) == label


def test_label_in_a_file_with_spaces_is_reported(tmp_path):
    path = tmp_path / 'spaces.csv'
    path.write_text(line_of(SAMPLE, 'two words') + '\n')
    dataset = read_dataset(str(path))
    assert len(dataset) == 0
    assert 'not a single token' in str(dataset.problems[0])


def test_writing_nan_is_refused(tmp_path):
    demo = random_demonstration(np.random.default_rng(0), n=3)
    demo.samples[1, 4] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        write_dataset(str(tmp_path / 'x.csv'), [demo])
    assert not (tmp_path / 'x.csv').exists()


def test_append_keeps_existing_lines_and_adds_a_whole_one(tmp_path):
    path = tmp_path / 'grow.csv'
    path.write_text(line_of(SAMPLE, 'lift'))  # no final line break
    demo = random_demonstration(np.random.default_rng(1), n=4, label='grasp')
    append_demonstration(str(path), demo)
    append_demonstration(str(path), demo)
    lines = path.read_text().split('\n')
    assert lines[0] == line_of(SAMPLE, 'lift')
    assert lines[-1] == ''
    dataset = read_dataset(str(path), strict=True)
    assert [d.label for d in dataset] == ['lift', 'grasp', 'grasp']
    assert os.listdir(tmp_path) == ['grow.csv']  # no temporary or lock files left


def test_append_copies_a_large_file_without_holding_it_in_memory(tmp_path):
    """An hour of recording makes a dataset of tens of MB, rewritten by every save: the
    memory a save takes must not grow with it (bench_soak measured this)."""
    import tracemalloc
    path = tmp_path / 'large.csv'
    line = (line_of(SAMPLE, 'lift') + '\n').encode()
    with open(path, 'wb') as handle:
        handle.write(line * (16_000_000 // len(line)))
    before = path.read_bytes()
    tracemalloc.start()
    append_demonstration(str(path), random_demonstration(np.random.default_rng(3), n=4))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 4_000_000, f'{peak / 1e6:.1f} MB to append to a {len(before) / 1e6:.0f} MB file'
    assert path.read_bytes().startswith(before)


def test_a_killed_writers_temporary_file_is_cleaned_up_by_the_next_write(tmp_path):
    path = tmp_path / 'data.csv'
    path.write_text(line_of(SAMPLE, 'lift') + '\n')
    (tmp_path / '.data.csv.k3j_9xQa').write_text('half a line')   # as mkstemp names them
    (tmp_path / '.other.csv.k3j_9xQa').write_text('not ours')
    append_demonstration(str(path), random_demonstration(np.random.default_rng(4), n=2))
    assert sorted(os.listdir(tmp_path)) == ['.other.csv.k3j_9xQa', 'data.csv']
    assert len(read_dataset(str(path), strict=True)) == 2


def test_append_creates_a_missing_file(tmp_path):
    path = tmp_path / 'sub' / 'new.csv'
    append_demonstration(str(path), random_demonstration(np.random.default_rng(2), n=2))
    assert len(read_dataset(str(path), strict=True)) == 1


def test_killed_writer_never_leaves_a_half_written_line(tmp_path):
    """SIGKILL a process appending large demonstrations at random moments."""
    path = tmp_path / 'killed.csv'
    source_dir = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', 'src'))
    script = textwrap.dedent(f'''
        import sys, numpy as np
        sys.path.insert(0, {source_dir!r})
        from lfd_actions.dataset import Demonstration, append_demonstration
        rng = np.random.default_rng(int(sys.argv[1]))
        samples = rng.normal(size=(3000, 32))
        print('ready', flush=True)
        while True:
            append_demonstration({str(path)!r}, Demonstration(samples, 'push'))
            print('appended', flush=True)
    ''')
    rng = np.random.default_rng(0)
    for attempt in range(6):
        writer = subprocess.Popen([sys.executable, '-c', script, str(attempt)],
                                  stdout=subprocess.PIPE, text=True)
        assert writer.stdout.readline().strip() == 'ready'
        if attempt == 0:
            # One whole demonstration first, however slow the machine (an append
            # took over 0.6 s beside two CPU burners, and no file was left to
            # check): the kills below then land in later appends.
            assert writer.stdout.readline().strip() == 'appended'
        try:
            writer.wait(timeout=rng.uniform(0.05, 0.6))
        except subprocess.TimeoutExpired:
            writer.send_signal(signal.SIGKILL)
            writer.wait()
        writer.stdout.close()
        if path.exists():
            dataset = read_dataset(str(path), strict=True)
            assert all(len(d) == 3000 and d.label == 'push' for d in dataset)
    assert path.exists() and len(read_dataset(str(path), strict=True)) >= 1


def test_demonstration_rejects_wrong_shapes():
    with pytest.raises(ValueError, match=r'shape \(n, 32\)'):
        Demonstration(np.zeros((3, 31)))


def test_from_arrays_places_each_quantity():
    n = 4
    demo = Demonstration.from_arrays(np.arange(n), np.ones((n, 8)), 2 * np.ones((n, 8)),
                                     3 * np.ones((n, 8)), np.full((n, 3), 4.0), np.full((n, 4), 0.5),
                                     label='sweep')
    assert np.all(demo.joint_positions == 1) and np.all(demo.joint_velocities == 2)
    assert np.all(demo.samples[:, 3:25:3] == 3)
    assert np.all(demo.tool_positions == 4) and np.all(demo.tool_orientations == 0.5)


def test_group_labels_split_on_bar():
    demo = random_demonstration(np.random.default_rng(0), n=2, label='grasp|lift')
    assert demo.labels == ['grasp', 'lift']


def test_real_files_round_trip_byte_for_byte(real_data, tmp_path):
    for name in sorted(os.listdir(real_data)):
        if not name.endswith('.csv'):
            continue
        original = os.path.join(real_data, name)
        dataset = read_dataset(original, strict=True)
        copy = tmp_path / name
        write_dataset(str(copy), dataset.demonstrations)
        with open(original, 'rb') as handle:
            assert copy.read_bytes() == handle.read(), name


def test_dataset_counts_labels():
    rng = np.random.default_rng(0)
    dataset = Dataset([random_demonstration(rng, 2, 'lift'), random_demonstration(rng, 2, 'lift'),
                       random_demonstration(rng, 2, 'push')])
    assert dataset.label_counts() == {'lift': 2, 'push': 1}


def test_shifted_tool_columns_are_warned_about_but_kept(tmp_path):
    shifted = SAMPLE[:25] + ['0'] + SAMPLE[25:31]  # a 0 before x, w lost
    path = tmp_path / 'shifted.csv'
    path.write_text(line_of(SAMPLE, 'lift') + '\n' + line_of(shifted, 'grasp') + '\n')
    dataset = read_dataset(str(path))
    assert [d.label for d in dataset] == ['lift', 'grasp']
    assert len(dataset.warnings) == 1 and dataset.warnings[0].line == 2
    assert 'not unit quaternions' in str(dataset.warnings[0])

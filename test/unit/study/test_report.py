"""The study's report: figures 9 and 10, improvements, the paired Wilcoxon test, failures apart."""
import json

import pytest
from scipy.stats import wilcoxon

from lfd_actions.study.report import main, summarize
from lfd_actions.study.trials_file import HEADER, TrialRow

PAD, JOYSTICK = 'xbox360', 'kinova_joystick'


def trials(times, task='place_in_bowl'):
    """Rows from {participant: (pad seconds, joystick seconds)}; None is a failed trial."""
    rows = []
    for participant, pair in times.items():
        for controller, seconds in zip((PAD, JOYSTICK), pair):
            rows.append(TrialRow(participant, controller, task, 1, 300.0 if seconds is None else seconds,
                                 seconds is not None))
    return rows


SEVEN = {'P1': (40, 60), 'P2': (35, 50), 'P3': (52, 49), 'P4': (30, 61), 'P5': (45, 70),
         'P6': (38, 39), 'P7': (50, 80)}


def test_faster_counts_improvements_and_the_wilcoxon_test():
    figures = summarize(trials(SEVEN))['tasks']['place_in_bowl']
    assert figures['faster'] == {PAD: 6, JOYSTICK: 1} and figures['pairs'] == 7
    gains = [j - p for p, j in SEVEN.values()]
    assert figures['mean_improvement'] == pytest.approx(sum(gains) / 7)
    assert figures['median_improvement'] == pytest.approx(sorted(gains)[3])
    expected = wilcoxon([p for p, _ in SEVEN.values()], [j for _, j in SEVEN.values()]).pvalue
    assert figures['wilcoxon_p'] == pytest.approx(expected)
    assert figures['baseline'] == JOYSTICK and figures['improved'] == PAD


def test_failed_trials_are_counted_apart_and_break_the_pair():
    times = dict(SEVEN, P8=(None, 55), P9=(41, None))
    figures = summarize(trials(times))['tasks']['place_in_bowl']
    assert figures['pairs'] == 7
    assert figures['failed'] == {PAD: 1, JOYSTICK: 1} and figures['trials'] == {PAD: 9, JOYSTICK: 9}
    assert figures['mean_seconds'][JOYSTICK] == pytest.approx((sum(j for _, j in SEVEN.values()) + 55) / 8)


def test_repeated_trials_are_averaged_per_participant():
    rows = trials({'P1': (40, 60), 'P2': (30, 50)})
    rows.append(TrialRow('P1', PAD, 'place_in_bowl', 2, 20.0, True))
    figures = summarize(rows)['tasks']['place_in_bowl']
    assert figures['mean_seconds'][PAD] == pytest.approx((30 + 30) / 2)


def test_fewer_than_two_pairs_says_so_instead_of_a_p_value():
    figures = summarize(trials({'P1': (40, 60), 'P2': (None, 50)}))['tasks']['place_in_bowl']
    assert figures['pairs'] == 1 and figures['wilcoxon_p'] is None
    assert 'fewer than 2 complete pairs' in figures['note']


def test_one_controller_only_is_no_comparison():
    rows = [r for r in trials(SEVEN) if r.controller == PAD]
    figures = summarize(rows)['tasks']['place_in_bowl']
    assert figures['wilcoxon_p'] is None and 'needs exactly two' in figures['note']


def test_the_cli_prints_json_plots_and_reports_skipped_rows(tmp_path, capsys):
    path = tmp_path / 'trials.csv'
    lines = [','.join(HEADER)] + [f'{r.participant},{r.controller},{r.task},1,{r.seconds},'
                                  f'{int(r.success)}' for r in trials(SEVEN) + trials(SEVEN, 'stack_three')]
    path.write_text('\n'.join(lines + ['P9,xbox360,stack_three,1,oops,1']) + '\n')
    prefs = tmp_path / 'prefs.csv'
    prefs.write_text('participant,preferred\n' + ''.join(f'{p},{PAD if p != "P3" else JOYSTICK}\n'
                                                          for p in SEVEN) + 'bad row\n')
    assert main([str(path), '--preferences', str(prefs), '--json', '--plot', str(tmp_path / 'figures')]) == 0
    out, err = capsys.readouterr()
    figures = json.loads(out)
    assert set(figures['tasks']) == {'place_in_bowl', 'stack_three'}
    assert figures['tasks']['stack_three']['faster'] == {PAD: 6, JOYSTICK: 1}
    assert figures['preferences'] == {JOYSTICK: 1, PAD: 6}
    assert f'{path}:30: seconds must be a number' in err and f'{prefs}:9:' in err
    assert (tmp_path / 'figures' / 'faster.png').stat().st_size > 1000
    assert (tmp_path / 'figures' / 'preferences.png').stat().st_size > 1000


def test_the_cli_text_and_an_unreadable_file(tmp_path, capsys):
    path = tmp_path / 'trials.csv'
    path.write_text(','.join(HEADER) + '\n' + ''.join(
        f'{r.participant},{r.controller},{r.task},1,{r.seconds},{int(r.success)}\n' for r in trials(SEVEN)))
    assert main([str(path)]) == 0
    out = capsys.readouterr().out
    assert 'faster with xbox360: 6, with kinova_joystick: 1' in out and 'Wilcoxon' in out
    assert main([str(tmp_path / 'none.csv')]) == 2
    assert 'cannot read' in capsys.readouterr().err


def assisted(times, task='place_in_bowl'):
    """Rows from {(participant, seed): ((none s, effort), (blend s, effort))}; None s is a failure."""
    rows = []
    for (participant, seed), pair in times.items():
        for assist, (seconds, effort) in zip(('none', 'blend'), pair):
            rows.append(TrialRow(participant, PAD, task, 1, 300.0 if seconds is None else seconds,
                                 seconds is not None, {'seed': str(seed), 'assist': assist,
                                                       'input_effort': str(effort)}))
    return rows


PAIRS = {('U1', 1): ((50, 30), (35, 20)), ('U2', 2): ((42, 25), (30, 15)), ('U3', 3): ((61, 40), (40, 22)),
         ('U4', 4): ((38, 20), (36, 19)), ('U5', 5): ((70, 45), (41, 25)), ('U6', 6): ((45, 28), (47, 27)),
         ('U7', 7): ((None, 90), (52, 31))}


def test_assistance_is_compared_paired_by_participant_and_scene():
    rows = assisted(PAIRS)
    rows.append(TrialRow('U1', PAD, 'place_in_bowl', 2, 99.0, True, {'seed': '9', 'assist': 'blend'}))  # no pair
    figures = summarize(rows)['assistance']['place_in_bowl/xbox360/blend']
    assert figures['pairs'] == 7 and figures['succeeded'] == {'none': 6, 'blend': 7}
    both = [k for k, (n, b) in PAIRS.items() if n[0] is not None]
    none, blend = [PAIRS[k][0][0] for k in both], [PAIRS[k][1][0] for k in both]
    seconds = figures['seconds']
    assert seconds['pairs'] == 6 and seconds['median'] == {'none': 47.5, 'blend': 38.0}
    assert seconds['lower_percent'] == pytest.approx(20.0)
    assert seconds['wilcoxon_p'] == pytest.approx(wilcoxon(blend, none).pvalue)
    effort = figures['input_effort']
    assert effort['median'] == {'none': 29.0, 'blend': 21.0}
    assert effort['wilcoxon_p'] == pytest.approx(wilcoxon([PAIRS[k][1][1] for k in both],
                                                          [PAIRS[k][0][1] for k in both]).pvalue)


def test_controllers_are_compared_on_the_unassisted_rows_and_the_text_says_it_all(tmp_path, capsys):
    rows = assisted(PAIRS) + [TrialRow(p, JOYSTICK, 'place_in_bowl', 1, 80.0, True, {'seed': str(s), 'assist': 'none'})
                              for p, s in PAIRS]
    summary = summarize(rows)
    assert summary['tasks']['place_in_bowl']['trials'] == {PAD: 7, JOYSTICK: 7}  # the blend rows left out
    assert list(summary['assistance']) == ['place_in_bowl/xbox360/blend']
    from lfd_actions.study.report import text
    lines = text(summary)
    assert 'assistance, place_in_bowl with xbox360: 7 pair(s) of participant and scene' in lines
    assert 'blend against none: median time 20% lower; Wilcoxon signed-rank, paired, two-sided: p = ' in lines
    assert 'blend: median 38.0 s, input effort median 21.0 s; 7 of 7 trial(s) succeeded' in lines


def test_files_without_the_assist_column_have_no_assistance_comparison():
    assert summarize(trials(SEVEN))['assistance'] == {}
    one = assisted({('U1', 1): ((50, 30), (35, 20))})
    assert 'fewer than 2 complete pairs' in summarize(one)['assistance']['place_in_bowl/xbox360/blend']['note']

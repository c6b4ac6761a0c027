"""The logic of the ClassifyAction service, without ROS.

``ClassificationService`` answers classification requests and confirmations
with plain values (``Answer``, ``ConfirmAnswer``); the node
(``lfd_actions.nodes.classify_action``) only converts messages and wires
topics and services around it. Every bad request becomes an answer with
``success=False`` and a reason; nothing here raises on a request.

Never a torn dataset: the classifier is never modified once a classification
may read it. Each answer reads the current ``Model`` (a frozen value holding
a fitted classifier) once, in one attribute read, and uses it for the whole
call. A confirmation builds a new classifier (a shallow copy of the current
one, to which the new demonstration is added: ``KNeighborsDTW.add`` appends
it to the stored arena and gives the copy a new snapshot, while the original
goes on reading its own, so the copy's addition never shows in it), appends the demonstration to the dataset file, and
only then swaps in the new ``Model``. So a call that overlaps an update sees
the old dataset or the new one, and a failed append changes nothing.
"""
from __future__ import annotations

import copy
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..classify.classifier import DEFAULT_K, KNeighborsDTW
from ..classify.voting import Neighbour
from ..dataset import (GROUP_SEPARATOR, JOINT_NAMES, DatasetError, Demonstration,
                       append_demonstration, read_dataset, validate_label)
from ..segment.options import SegmentationOptions
from ..segment.segmentation import Segment, segment_and_classify

UNSUPERVISED = ('unsupervised mode (~supervised: false): nothing is ever added to the dataset')
READ_ONLY = ('no dataset file to learn into: the embedded default dataset is never written; '
             'start the node with ~dataset:=PATH (a copy, or a new file) to learn')
HISTORY = 100  # classifications kept for ConfirmAction (by id)


@dataclass(frozen=True)
class Answer:
    """What ClassifyAction answers (and the node publishes on ~result)."""

    success: bool
    message: str = ''
    id: int = 0
    label: str = ''
    confidence: float = 0.0
    neighbours: Tuple[Neighbour, ...] = ()
    k: int = 0
    method: str = ''
    dataset_size: int = 0
    samples: int = 0
    duration: float = 0.0
    segments: Tuple[Segment, ...] = ()  # lfd_actions.segment.segmentation.Segment, with segment: true


@dataclass(frozen=True)
class ConfirmAnswer:
    """What ConfirmAction answers."""

    success: bool
    message: str = ''
    id: int = 0
    guess: str = ''
    corrected: bool = False
    dataset_size: int = 0


@dataclass(frozen=True)
class Model:
    """A fitted classifier and what it holds; never modified once made."""

    classifier: KNeighborsDTW
    size: int
    label_counts: Tuple[Tuple[str, int], ...]
    generation: int = 0

    @classmethod
    def of(cls, classifier: KNeighborsDTW, demonstrations: Sequence[Demonstration]) -> 'Model':
        return cls(classifier, len(demonstrations), _count_labels(demonstrations))

    def with_added(self, demo: Demonstration) -> 'Model':
        """A new model holding ``demo`` too; this one stays as it was."""
        classifier = copy.copy(self.classifier)
        classifier.add(demo)
        classifier.precompute()  # here, in the confirmation, rather than in the next request
        counts = dict(self.label_counts)
        counts[demo.label] = counts.get(demo.label, 0) + 1
        return Model(classifier, self.size + 1, tuple(sorted(counts.items())), self.generation + 1)


@dataclass
class _Record:
    """A classification that may still be confirmed."""

    demo: Demonstration
    guess: str
    confirmed_as: Optional[str] = None


@dataclass
class LoadedDatasets:
    """The demonstrations a node starts with, and what it should report."""

    demonstrations: List[Demonstration] = field(default_factory=list)
    problems: List[DatasetError] = field(default_factory=list)
    warnings: List[DatasetError] = field(default_factory=list)
    unlabelled: int = 0
    per_file: List[Tuple[str, int]] = field(default_factory=list)
    missing_dataset: bool = False

    def label_counts(self) -> Dict[str, int]:
        return dict(_count_labels(self.demonstrations))

    def summary(self) -> str:
        """One line: how many demonstrations, from where, of which labels."""
        counts = ', '.join(f'{label} {count}' for label, count in self.label_counts().items())
        files = ', '.join(f'{path} ({count})' for path, count in self.per_file)
        text = f'{len(self.demonstrations)} labelled demonstrations'
        if files:
            text += f' from {files}'
        if counts:
            text += f': {counts}'
        if self.problems:
            text += f'; skipped {len(self.problems)} malformed lines'
        if self.unlabelled:
            text += f'; ignored {self.unlabelled} unlabelled demonstrations'
        return text


def load_datasets(dataset: Optional[str], more: Sequence[str] = (),
                  strict: bool = False) -> LoadedDatasets:
    """Read the node's dataset file (which may not exist yet) and the read-only extra files.

    Raises DatasetError for an extra file that cannot be read, or a dataset
    path that exists but is not a readable file.
    """
    loaded = LoadedDatasets()
    paths = ([dataset] if dataset else []) + list(more)
    for index, path in enumerate(paths):
        try:
            part = read_dataset(path, strict=strict)
        except DatasetError as error:
            if index == 0 and dataset and error.reason == 'no such file':
                loaded.missing_dataset = True
                loaded.per_file.append((path, 0))
                continue
            raise
        labelled = [d for d in part if d.label]
        loaded.unlabelled += len(part) - len(labelled)
        loaded.demonstrations.extend(labelled)
        loaded.problems.extend(part.problems)
        loaded.warnings.extend(part.warnings)
        loaded.per_file.append((path, len(labelled)))
    return loaded


def check_joint_names(names: Sequence[str]) -> None:
    """Raise ValueError unless ``names`` is empty (the default) or the MICO's 8 joints in order."""
    names = list(names)
    if names and names != list(JOINT_NAMES):
        raise ValueError(f'joint_names must be {", ".join(JOINT_NAMES)} in this order '
                         f'(or empty), got {len(names)}: {", ".join(names)}')


class ClassificationService:
    """Classify demonstrations against a dataset and learn from confirmations.

    Parameters
    ----------
    classifier : KNeighborsDTW
        Fitted on ``demonstrations``; from now on this object owns it and
        never modifies it (a confirmation works on a copy).
    demonstrations : sequence of Demonstration
        What the classifier was fitted with (for sizes and label counts).
    dataset_path : str or None
        The file a confirmed demonstration is appended to; None: read-only.
    supervised : bool
        Whether confirmations add demonstrations at all.
    history : int
        How many recent classifications can still be confirmed by id.
    append : callable
        ``append(path, demo)``, crash-safe (``dataset.append_demonstration``).
    segmentation : SegmentationOptions
        How ``segment: true`` requests are partitioned.
    """

    def __init__(self, classifier: KNeighborsDTW, demonstrations: Sequence[Demonstration] = (),
                 dataset_path: Optional[str] = None, supervised: bool = True,
                 history: int = HISTORY,
                 append: Callable[[str, Demonstration], None] = append_demonstration,
                 clock: Callable[[], float] = time.monotonic,
                 segmentation: SegmentationOptions = SegmentationOptions()):
        self._model = Model.of(classifier, demonstrations)
        self.segmentation = segmentation
        self.dataset_path = dataset_path
        self.supervised = supervised
        self.history = history
        self._append = append
        self._clock = clock
        self._latest: object = None  # a Demonstration, or the reason the last one was refused
        self._records: 'OrderedDict[int, _Record]' = OrderedDict()
        self._next_id = 1
        self._records_lock = threading.Lock()
        self._write_lock = threading.Lock()

    @property
    def model(self) -> Model:
        """The current model (a snapshot: later confirmations do not change it)."""
        return self._model

    # The most recent demonstration from the topic --------------------------

    def receive(self, demo: Demonstration) -> None:
        """Remember ``demo`` as the most recent demonstration (for empty requests)."""
        self._latest = demo

    def receive_invalid(self, reason: str) -> None:
        """Remember that the most recent demonstration could not be used, and why."""
        self._latest = reason

    # Classification --------------------------------------------------------

    def refusal(self, reason: str, model: Optional[Model] = None) -> Answer:
        model = model or self._model
        return Answer(False, reason, k=model.classifier.k_, method=model.classifier.method,
                      dataset_size=model.size)

    def classify(self, demo: Optional[Demonstration] = None, k: int = 0,
                 segment: bool = False) -> Answer:
        """Classify ``demo`` (None: the most recent one received) with ``k`` neighbours (0: default)."""
        started = self._clock()
        model = self._model  # one read: this call uses this dataset throughout
        classifier = model.classifier
        if demo is None:
            latest = self._latest
            if latest is None:
                return self.refusal('no demonstration: the request holds no samples and none '
                                    'has arrived on the topic yet', model)
            if isinstance(latest, str):
                return self.refusal(f'the most recent demonstration on the topic could not be '
                                    f'used: {latest}', model)
            demo = latest
        k = int(k) if k else classifier.k_  # automatic: follows the store as it grows
        if k < 0:
            return self.refusal(f'k must be >= 0 (0: the node default), got {k}', model)
        try:
            prepared = classifier.prepare(demo)
        except ValueError as error:
            return self.refusal(f'cannot classify this demonstration: {error}', model)
        if model.size == 0:
            # Nothing to compare with; in supervised mode its true label can still
            # be given (ConfirmAction), which starts the dataset.
            learnable = self.supervised and self.dataset_path is not None
            record_id = self._remember(demo, '') if learnable else 0
            hint = (f'; give its true label with ConfirmAction (id {record_id}) to start it'
                    if learnable else '')
            return Answer(False, 'the dataset is empty: nothing to compare with' + hint,
                          id=record_id, k=k, method=classifier.method, samples=len(demo))
        k = min(k, model.size)  # a small dataset (just started, say) votes with all it has
        if segment:
            return self._segmented(model, demo, k, started)
        try:
            result = classifier.classify(prepared, k)
        except ValueError as error:
            return self.refusal(f'cannot classify this demonstration: {error}', model)
        record_id = self._remember(demo, result.label)
        return Answer(True, '', record_id, result.label, float(result.confidence),
                      tuple(result.neighbours), k, classifier.method, model.size, len(demo),
                      self._clock() - started)

    def _segmented(self, model: Model, demo: Demonstration, k: int, started: float) -> Answer:
        """A recording of several primitives: its parts, each classified.

        ``label`` is the sequence (``a|b|c``) and ``confidence`` the smallest
        vote share of its parts; a group recording cannot be confirmed (id 0),
        since it is not one primitive to learn from.
        """
        classifier = model.classifier
        try:
            parts = segment_and_classify(classifier, demo, self.segmentation, k)
        except ValueError as error:
            return self.refusal(f'cannot segment this demonstration: {error}', model)
        segments = tuple(parts)
        return Answer(True, parts.note, 0, '|'.join(s.label for s in segments),
                      min((s.confidence for s in segments), default=0.0), (), k,
                      classifier.method, model.size, len(demo), self._clock() - started, segments)

    def warm_up(self, sample: Optional[Demonstration] = None) -> float:
        """Classify once so compiled kernels are loaded; returns the seconds it took.

        ``sample`` is one stored demonstration; with None (an empty dataset) a
        synthetic pair is compared with the same settings instead.
        """
        started = self._clock()
        classifier = self._model.classifier
        if sample is None or self._model.size == 0:
            from ..classify.synthetic import make_demonstration
            rng = np.random.default_rng(0)
            scratch = KNeighborsDTW(k=1, method=classifier.method, band=classifier.band,
                                    weights=classifier.weights, features=classifier.features,
                                    n_bins=classifier.n_bins)
            scratch.fit([make_demonstration('lift', rng)])
            scratch.classify(make_demonstration('push', rng), 1)
        else:
            classifier.classify(sample)
        return self._clock() - started

    def _remember(self, demo: Demonstration, guess: str) -> int:
        with self._records_lock:
            record_id = self._next_id
            self._next_id += 1
            self._records[record_id] = _Record(demo, guess)
            while len(self._records) > self.history:
                self._records.popitem(last=False)
        return record_id

    # Supervision -----------------------------------------------------------

    def confirm(self, label: str, classification_id: int = 0) -> ConfirmAnswer:
        """Give the true ``label`` of classification ``classification_id`` (0: the most recent)."""
        if not self.supervised:
            return self._refuse_confirm(UNSUPERVISED)
        if self.dataset_path is None:
            return self._refuse_confirm(READ_ONLY)
        if not label:
            return self._refuse_confirm('give the true label (it is empty)')
        try:
            validate_label(label)
        except ValueError as error:
            return self._refuse_confirm(str(error))
        if GROUP_SEPARATOR in label:
            return self._refuse_confirm(f'label {label!r} names a group recording '
                                        f'({GROUP_SEPARATOR!r}); give one primitive\'s label')
        with self._write_lock:  # one confirmation at a time: none is lost
            with self._records_lock:
                if not self._records:
                    return self._refuse_confirm('nothing has been classified yet')
                record_id = classification_id or next(reversed(self._records))
                record = self._records.get(record_id)
            if record is None:
                return self._refuse_confirm(
                    f'no classification with id {record_id} (the last {self.history} are kept)')
            if record.confirmed_as is not None:
                return self._refuse_confirm(
                    f'classification {record_id} was already confirmed as {record.confirmed_as!r}')
            demo = Demonstration(record.demo.samples, label, record.demo.source,
                                 text=record.demo.text)
            try:
                model = self._model.with_added(demo)
            except ValueError as error:
                return self._refuse_confirm(f'cannot learn this demonstration: {error}')
            try:
                self._append(self.dataset_path, demo)
            except (OSError, ValueError) as error:
                reason = getattr(error, 'strerror', None) or str(error)
                return self._refuse_confirm(f'could not append to {self.dataset_path}: {reason}; '
                                            'nothing was added')
            self._model = model  # the swap: later calls see the new dataset
            record.confirmed_as = label
        return ConfirmAnswer(True, '', record_id, record.guess,
                             bool(record.guess) and label != record.guess, model.size)

    def _refuse_confirm(self, reason: str) -> ConfirmAnswer:
        return ConfirmAnswer(False, reason, dataset_size=self._model.size)


def describe_k(classifier: KNeighborsDTW) -> str:
    """How many neighbours vote and why, for the node's log."""
    if classifier.k is not None:
        return f'k = {classifier.k} (~k)'
    counts = classifier.label_counts_
    if not counts:
        return f'k automatic (now {classifier.k_}: nothing stored yet)'
    smallest = min(counts.values())
    fewest = ', '.join(sorted(label for label, count in counts.items() if count == smallest))
    return (f'k automatic: {classifier.k_} ({DEFAULT_K} at most, never more than the smallest '
            f'label\'s count: {fewest} {smallest})')


def describe_mirror(classifier: KNeighborsDTW) -> str:
    """Whether queries are also compared reflected, and which labels are not, for the log."""
    if not classifier.mirroring_:
        return 'no mirrored comparison'
    pairs = sorted(' / '.join(sorted(pair)) for pair in classifier.mirror_pairs_)
    if not pairs:
        return f'mirror {classifier.mirror}: compared as recorded and reflected left for right'
    return (f'mirror {classifier.mirror}: compared as recorded and reflected left for right, but '
            f'for labels taught as mirror images ({", ".join(pairs)})')


def _count_labels(demonstrations: Sequence[Demonstration]) -> Tuple[Tuple[str, int], ...]:
    counts: Dict[str, int] = {}
    for demo in demonstrations:
        counts[demo.label] = counts.get(demo.label, 0) + 1
    return tuple(sorted(counts.items()))

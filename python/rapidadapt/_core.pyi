# Type information for rapidadapt._core (the pybind11 module). tests/python/test_stubs.py checks
# that every public name of the module is declared here.
import os
from typing import Any, Protocol, Sequence, overload
import numpy as np
import numpy.typing as npt

__version__: str

# --- core (confidence, keeping rules, stores, learners, measures) ---
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int32]
BoolArray = npt.NDArray[np.bool_]
ArrayLike = npt.ArrayLike

def confidence(alpha: ArrayLike, u: float) -> FloatArray:
    """C_k = P(w_k >= 1 - u) under Dir(alpha), for every k; alpha of shape (m,) or (N, m)."""
def confidence_change(alpha: ArrayLike, j: int | ArrayLike, u: float) -> FloatArray:
    """The exact change of every C_k when alpha_j -> alpha_j + 1; alpha (m,) with int j, or (N, m) with j int
    or (N,)."""

class SignificanceConfig:
    """The thesis' keeping rule: keep a datum when E >= theta."""
    def __init__(self, *, theta: float = 1e-06, u: float = 0.5, criterion: str = "decision", liveness: bool = True,
                 forget: str = "switch", capacity: int = 0, estimator: str = "mean") -> None: ...
    @property
    def theta(self) -> float:
        """Significance threshold, 0 < theta < 1: keep when E >= theta."""
    @property
    def u(self) -> float:
        """Integration limit of the degree of confidence, 0 < u <= 0.5."""
    @property
    def criterion(self) -> str:
        """'decision' (E of the behavior decided) or 'observed' (of the datum's own behavior)."""
    @property
    def liveness(self) -> bool:
        """True: the liveness guard keeps a datum that would otherwise freeze the store."""
    @property
    def forget(self) -> str:
        """'switch' (forget the old behavior's data on a change) or 'none'."""
    @property
    def capacity(self) -> int:
        """Data held at most, the oldest deleted first (0: no limit)."""
    @property
    def estimator(self) -> str:
        """How counts become P(B): 'mean' (the Dirichlet mean, (n + 1) / (N + m)) or 'ml' (maximum likelihood,
        n / N; uniform while N = 0)."""

class KeepAll:
    """Baseline: every datum is counted (Eq. 3.4/3.5)."""
    def __init__(self, *, estimator: str = "mean") -> None: ...
    @property
    def estimator(self) -> str:
        """How counts become P(B): 'mean' (the Dirichlet mean, (n + 1) / (N + m)) or 'ml' (maximum likelihood,
        n / N; uniform while N = 0)."""

class Window:
    """Baseline: the last n data are kept."""
    def __init__(self, n: int, *, estimator: str = "mean") -> None: ...
    @property
    def n(self) -> int:
        """How many of the latest data are kept."""
    @property
    def estimator(self) -> str:
        """How counts become P(B): 'mean' (the Dirichlet mean, (n + 1) / (N + m)) or 'ml' (maximum likelihood,
        n / N; uniform while N = 0)."""

class Forgetting:
    """Baseline: counts decay by `decay` before each datum is added."""
    def __init__(self, decay: float, *, estimator: str = "mean") -> None: ...
    @property
    def decay(self) -> float:
        """Factor in (0, 1] the counts are multiplied by before each datum."""
    @property
    def estimator(self) -> str:
        """How counts become P(B): 'mean' (the Dirichlet mean, (n + 1) / (N + m)) or 'ml' (maximum likelihood,
        n / N; uniform while N = 0)."""

KeepingRule = SignificanceConfig | KeepAll | Window | Forgetting

class Verdict:
    """What a store did with one offered datum."""
    @property
    def kept(self) -> bool:
        """True when the store kept the datum (its count went up by one)."""
    @property
    def change(self) -> float:
        """E, the size of the change of confidence the datum makes (the significance rule keeps it when E >=
        theta); NaN for the baselines KeepAll, Window and Forgetting, which do not evaluate it."""
    @property
    def evicted(self) -> int | None:
        """The behavior of the datum deleted to make room (forget='switch', a capacity or a Window), or None
        when nothing was deleted."""
    @property
    def guarded(self) -> bool:
        """True when the liveness guard kept the datum although E < theta."""

class EvidenceStore:
    """One store of kept data over m behaviors (design.md §4.4): each offered datum (a behavior index) is kept
    or discarded by the store's keeping rule, and the kept counts are what the learners turn into P(B) or a
    CPT row. With the default SignificanceConfig (forget='switch') a kept datum of behavior j deletes the
    oldest kept datum of another behavior, so the store stays small. offer() allocates nothing."""
    def __init__(self, m: int, rule: KeepingRule = ...) -> None:
        """A store over m >= 2 behaviors with a keeping rule (default SignificanceConfig()). ValueError for m
        < 2 or a bad rule."""
    def offer(self, j: int) -> Verdict:
        """Offers one datum of behavior j (0 <= j < m) and returns the Verdict: kept or not, E, the evicted
        behavior, guarded. ValueError for j out of range."""
    def offer_batch(self, j: ArrayLike) -> dict[str, npt.NDArray[Any]]:
        """Offer a sequence; returns arrays kept, change, evicted (-1: none), guarded."""
    def counts(self) -> FloatArray:
        """The kept count of each behavior, float64 of shape (m,) (fractional under Forgetting)."""
    def data(self) -> npt.NDArray[np.int64]:
        """Kept data in arrival order as an int64 array of shape (n, 2): (behavior, offer index); empty for
        KeepAll and Forgetting, which keep counts only."""
    def clear(self) -> None:
        """Forgets every kept datum and the offer count (the rule stays)."""
    def __len__(self) -> int:
        """The kept count, total rounded to an int."""
    @property
    def total(self) -> float:
        """The kept count over all behaviors, counts().sum()."""
    @property
    def behaviors(self) -> int:
        """m, the number of behaviors."""
    @property
    def offers(self) -> int:
        """Data offered so far, kept or not."""
    @property
    def rule(self) -> KeepingRule:
        """The keeping rule (SignificanceConfig, KeepAll, Window or Forgetting)."""

class LearnerLike(Protocol):
    """What a Python learner gives ControlLoop (design.md §4.10): behaviors, observe, posterior, act."""
    @property
    def behaviors(self) -> int: ...
    def observe(self, states: Any, b: int) -> Any: ...
    def posterior(self, states: Any) -> Any: ...
    def act(self, states: Any) -> int: ...

class Learner:
    """The learner contract (design.md §4.10) that ControlLoop, Run and checkpoints use; the base of
    PreferenceLearner and PolicyLearner. Not constructible: a Python learner for ControlLoop needs no base
    class, only behaviors, observe(states, b), posterior(states) and act(states)."""
    @property
    def type_name(self) -> str:
        """The type as named in checkpoints, e.g. 'PolicyLearner'."""
    @property
    def sensor_states(self) -> list[int]:
        """States per sensor; empty: no sensor model."""
    def evidence(self, states: npt.ArrayLike | None = None) -> float:
        """Kept data of the least-informed store a datum in these states would go to."""
    def confidence(self, states: npt.ArrayLike | None = None) -> float:
        """Degree of confidence (§4.1) of the behavior it would choose in these states."""
    @property
    def kind(self) -> str:
        """The learner's kind as a scenario names it: 'preference', 'policy' or 'state'."""
    @property
    def stored(self) -> float:
        """Data kept by all of the learner's stores."""
    @property
    def behaviors(self) -> int:
        """m, the number of behaviors."""
    @property
    def sensors(self) -> int:
        """Sensors of the sensor model (0: none)."""
    @property
    def rule(self) -> KeepingRule:
        """The keeping rule of the learner's stores."""

class PreferenceLearner(Learner):
    """Thesis chapter 3 (design.md §4.5): the user's preference, the prior P(B) over m behaviors, from one
    EvidenceStore. It has no sensor model: in a ControlLoop it ignores the states, its posterior is the
    prior and it acts on argmax P(B). Pickles, and save_model() writes it, with every kept datum."""
    def __init__(self, m: int, rule: KeepingRule = ...) -> None:
        """A learner over m >= 2 behaviors with a keeping rule (default SignificanceConfig()). ValueError for
        m < 2 or a bad rule."""
    def observe(self, b: int) -> Verdict:
        """Offers one demonstration of behavior b (0 <= b < m) to the store and updates prior(); returns the
        store's Verdict. ValueError for b out of range."""
    def observe_batch(self, b: ArrayLike) -> dict[str, npt.NDArray[Any]]:
        """Observe a whole sequence; returns arrays kept, guarded, change, evicted, choice, prior (N, m),
        stored."""
    def prior(self) -> FloatArray:
        """P(B), float64 of shape (m,), summing to 1: the rule's estimator over the kept counts ('mean': (1 +
        n_b) / (m + N); 'ml': n_b / N, uniform while N = 0)."""
    def counts(self) -> FloatArray:
        """The store's kept count per behavior, float64 of shape (m,)."""
    def choice(self) -> int:
        """argmax P(B), the lowest index on ties (what act() returns)."""
    @property
    def store(self) -> EvidenceStore:
        """The EvidenceStore behind P(B) (a view: it changes as the learner observes)."""

class PolicyVerdict:
    """Verdicts of one observation: the prior store's and each sensor's."""
    @property
    def prior(self) -> Verdict:
        """The Verdict of the behavior store (the prior P(B))."""
    @property
    def sensors(self) -> list[Verdict]:
        """One Verdict per sensor i: that of the store (i, s_i) the datum went to (a list of n Verdicts)."""

class PolicyLearner(Learner):
    """Thesis chapter 4 (design.md §4.6): the naive-Bayes behavior network B -> S1..Sn learned from
    demonstrations. The prior P(B) comes from one behavior store, and CPT_i[b, d] = P(S_i = d | B = b) from
    one EvidenceStore per sensor proposition (sensor i, state d), each keeping or discarding on its own.
    posterior(s) is Bel(B | s) by Pearl's messages (Eq. 3.2/3.3). States are integer arrays of shape (n,),
    one state 0..sensor_states[i]-1 per sensor; float states are a TypeError, never truncated. observe(),
    posterior() and act() allocate nothing in C++. Pickles, and save_model() writes it, with every store's
    contents."""
    def __init__(self, m: int, sensor_states: Sequence[int], rule: KeepingRule = ...) -> None:
        """A learner over m >= 2 behaviors and n = len(sensor_states) >= 1 sensors, sensor i having
        sensor_states[i] >= 2 states; every store uses `rule` (default SignificanceConfig()). ValueError
        otherwise."""
    def observe(self, states: ArrayLike, b: int) -> PolicyVerdict:
        """Offers one demonstration (s, b): b (0 <= b < m) to the behavior store and to the store (i, s_i) of
        every sensor; states of shape (n,). Returns the PolicyVerdict (the prior store's Verdict and one
        per sensor). TypeError for non-integer states; ValueError for another shape, a state or b out of
        range."""
    def observe_batch(self, states: ArrayLike, b: ArrayLike) -> dict[str, npt.NDArray[Any]]:
        """Observes N demonstrations in one call: states (N, n) and b (N,) integer arrays. Returns a dict of
        arrays, one row per datum: prior_kept (N,) bool, prior_change (N,), kept (N, n) bool, change (N,
        n), evicted (N, n) int (-1: none), posterior (N, m) (Bel(B | s) after the datum), stored (N,) (kept
        data over all stores). Errors as observe()."""
    def prior(self) -> FloatArray:
        """P(B) from the behavior store, float64 of shape (m,), summing to 1 (the rule's estimator)."""
    def cpt(self, i: int) -> FloatArray:
        """CPT_i = P(S_i | B) of sensor i (0 <= i < n), float64 of shape (m, sensor_states[i]); row b sums to
        1. ValueError for i out of range."""
    def posterior(self, states: ArrayLike) -> FloatArray:
        """Bel(B | s) = beta P(B) prod_i CPT_i[:, s_i] (Eq. 3.2/3.3) for hard evidence s of shape (n,):
        float64 of shape (m,), summing to 1. TypeError for non-integer states; ValueError for another shape
        or a state out of range."""
    def posterior_soft(self, lambdas: Sequence[ArrayLike]) -> FloatArray:
        """Bel(B | soft evidence): lambdas is a list of n likelihood vectors, lambdas[i] of shape
        (sensor_states[i],), finite, non-negative and not all zero; Bel(B) = beta P(B) prod_i CPT_i
        lambdas[i]. Returns (m,) float64. ValueError for the wrong count or shape or such values."""
    def posterior_batch(self, states: ArrayLike) -> FloatArray:
        """posterior() for N states at once: states (N, n) integer -> (N, m) float64, row r = Bel(B |
        states[r]). Errors as posterior()."""
    def act(self, states: ArrayLike) -> int:
        """The behavior the robot drives by in state s (shape (n,)): argmax Bel(B | s), the lowest index on
        ties. Errors as posterior()."""
    def to_network(self) -> BeliefNetwork:
        """The behavior network B -> S1..Sn with the current prior and CPTs, as a BeliefNetwork."""
    def store(self, i: int, d: int) -> EvidenceStore:
        """The EvidenceStore of proposition (sensor i, state d), over the m behaviors (a view). ValueError for
        i or d out of range."""
    @property
    def prior_store(self) -> EvidenceStore:
        """The behavior store behind prior() (a view)."""

class StateLearnerConfig:
    """Sizes of a StateLearner (design.md §4.11): capacity (states held at most), change_states (distinct
    contradicted states that declare a policy change) within change_window observations, modes (policies
    remembered at once) and recall_states (distinct states where another mode was right and the answer
    wrong that switch back to it) and merge_states (states two modes must share, all agreeing, to be taken
    as one policy). The generalizer's nearest expert: distance ('levels': sum of |s_i - s'_i|; 'vdm': the
    value difference metric of the mode's own labels, so sensors that do not tell the behaviors apart add
    nothing), temperature (0: only the nearest states vote; t > 0: every labelled state votes exp(-t (d -
    d_min))) and mirror (empty: none; else mirror[b] is behavior b seen in a left-right mirror, e.g. [0, 2,
    1] for forward, left, right, and every labelled state also votes mirrored: sensors reversed, label
    mirrored). generalizer 'tree' puts a classification tree over the splits s_i <= v in place of the
    nearest states (CART, Gini, grown to pure leaves; the labelled states of the query's leaf vote), with
    distance 'levels' and temperature 0. mapped_expert: the second expert (the previous mode's label
    through the map of labels between the modes) competes with the first; False: the first always answers.
    recall_by_generalizer: at a change, a mode with no label at a surprise's state is scored there by its
    generalizer's answer, at half a label's weight."""
    def __init__(self, capacity: int = 1024, change_states: int = 2, change_window: int = 200, modes: int = 4,
                 recall_states: int = 2, merge_states: int = 8, distance: str = "levels", temperature: float = 0.0,
                 mirror: Sequence[int] = (), generalizer: str = "nearest", mapped_expert: bool = True,
                 recall_by_generalizer: bool = False) -> None: ...
    @property
    def capacity(self) -> int:
        """States held at most."""
    @property
    def change_states(self) -> int:
        """Distinct contradicted states that declare a policy change."""
    @property
    def change_window(self) -> int:
        """Observations change_states must fall within."""
    @property
    def modes(self) -> int:
        """Policies remembered at once."""
    @property
    def recall_states(self) -> int:
        """Distinct states where another mode was right that switch back to it."""
    @property
    def merge_states(self) -> int:
        """States two modes must share, all agreeing, to be taken as one policy."""
    @property
    def distance(self) -> str:
        """The nearest expert's distance: 'levels' or 'vdm'."""
    @property
    def temperature(self) -> float:
        """Vote weight exp(-temperature (d - d_min)); 0: only the nearest states vote."""
    @property
    def mirror(self) -> list[int]:
        """Behavior b in a left-right mirror is mirror[b]; empty: no mirror."""
    @property
    def generalizer(self) -> str:
        """The generalizer's first expert: 'nearest' (the nearest labelled states) or 'tree' (a classification
        tree)."""
    @property
    def mapped_expert(self) -> bool:
        """Whether the mapped expert (the previous mode's label through the label map) competes with the
        first."""
    @property
    def recall_by_generalizer(self) -> bool:
        """Whether, at a change, a mode without a label at a surprise's state is scored by its generalizer
        (half a label's weight)."""

class StateLearner(Learner):
    """The state-keyed policy learner (design.md §4.11): per visited discretized state one evidence store per
    remembered policy (mode); change detection (contradicted labels in change_states distinct states within
    change_window observations, or another mode right where the answer was wrong in recall_states states)
    that switches to the mode that explains the recent surprises, else to a new one; and a generalizer for
    states the current mode was not taught (nearest taught states, or their vote mapped through the
    previous policy, whichever has been right more often lately)."""
    def __init__(self, m: int, sensor_states: Sequence[int], rule: KeepingRule = ...,
                 config: StateLearnerConfig = ...) -> None: ...
    def observe(self, states: ArrayLike, b: int) -> PolicyVerdict:
        """Offers one demonstration (s, b): states of shape (n,), 0 <= b < m. It may declare a policy change
        (a contradiction in change_states distinct states, or a recall) and then switches mode; then b goes
        to the current mode's store of s. Returns a PolicyVerdict whose every sensor entry is that store's
        Verdict. ValueError for another shape, a state or b out of range."""
    def observe_batch(self, states: ArrayLike, b: ArrayLike) -> dict[str, npt.NDArray[Any]]:
        """Observes N demonstrations: states (N, n) and b (N,) integer arrays. Returns a dict of arrays, one
        row per datum: kept (N,) bool, posterior (N, m) (Bel(B | s) after it), stored (N,). Errors as
        observe()."""
    def prior(self) -> FloatArray:
        """P(B) of all demonstrations (the behavior store)."""
    def posterior(self, states: ArrayLike) -> FloatArray:
        """Bel(B | s) for states of shape (n,), float64 of shape (m,): the current mode's store of s when it
        was taught there, else the generalizer (nearest taught states, or their vote mapped through the
        previous policy), else the previous mode's answer, else uniform (source() says which). ValueError
        for another shape or a state out of range."""
    def posterior_batch(self, states: ArrayLike) -> FloatArray:
        """posterior() for N states at once: states (N, n) integer -> (N, m) float64."""
    def act(self, states: ArrayLike) -> int:
        """The behavior the robot drives by in s (shape (n,)): argmax Bel(B | s), the lowest index on ties."""
    def label(self, states: ArrayLike, mode: int | None = None) -> int:
        """The behavior the current mode (or the given mode, 0 <= mode < modes) was taught in s, its store's
        argmax; -1 when that mode holds no label for s."""
    def experts(self, states: ArrayLike) -> tuple[int, int]:
        """The generalizer's experts' choices at s: (nearest, mapped); -1 where one has nothing to go on."""
    def is_fresh(self, states: ArrayLike) -> bool:
        """True if the current mode holds a label for s."""
    def source(self, states: ArrayLike) -> int:
        """How posterior(s) answers: 0 the current mode's store, 1 nearest states, 2 nearest states mapped
        through the previous policy, 3 the previous mode, 4 uniform."""
    def key(self, states: ArrayLike) -> int:
        """The mixed-radix index of s (sensor 0 most significant)."""
    @property
    def states_held(self) -> int:
        """Slots in use."""
    @property
    def fresh_states(self) -> int:
        """Slots with a label in the current mode."""
    @property
    def mode(self) -> int:
        """The current mode (policy), in [0, modes)."""
    @property
    def previous_mode(self) -> int:
        """The mode before the last change (-1: none)."""
    @property
    def change_count(self) -> int:
        """Changes declared so far."""
    @property
    def recall_count(self) -> int:
        """Changes that went back to a mode in use."""
    @property
    def change_modes(self) -> list[int]:
        """The mode each change switched to (last 64)."""
    @property
    def observations(self) -> int:
        """Demonstrations observed so far."""
    @property
    def changes(self) -> list[int]:
        """Observation counts at which changes were declared (last 64)."""
    @property
    def config(self) -> StateLearnerConfig:
        """The StateLearnerConfig it was built with."""

def adaptation_ticks(choice: ArrayLike, begin: int, end: int, label: int) -> int:
    """Ticks from the switch at `begin` until choice == label for good within [begin, end); -1: never."""
def ticks_to_reach(probability: ArrayLike, begin: int, end: int, level: float = 0.95) -> int:
    """Ticks from the switch at `begin` until probability[i] >= level for the first time within [begin, end)
    (i - begin + 1); -1: never. probability: float array of shape (T,), e.g. one column of a prior trace."""
def settle_ticks(kept: ArrayLike, taught: ArrayLike, begin: int, end: int, label: int) -> int:
    """Settling (the end of the thesis' region g): ticks from the switch at `begin` to the last tick in
    [begin, end) whose datum of behavior `label` was kept (i - begin + 1); -1: none kept. kept: bool (T,),
    taught: int (T,) (the demonstrated behavior per tick, -1: none)."""
def policy_adaptation_ticks(predicted: ArrayLike, intended: ArrayLike, alternative: ArrayLike, begin: int, end: int,
                            window: int = 20, level: float = 0.95) -> int:
    """Policy adaptation over the informative ticks (intended != alternative): ticks from the switch until a
    trailing window of `window` informative ticks agrees at >= level, and every later one does; -1: never."""
def rapidness(switch_interval: float, adaptation_time: float) -> float:
    """Rapidness (thesis 3.7): switch_interval / adaptation_time, both in the same unit (seconds or ticks); 0
    when adaptation_time is infinite (never adapted). ValueError unless switch_interval > 0 and
    adaptation_time > 0."""

class CheckpointError(ValueError): ...
class FileError(OSError): ...

def save_model(learner: Learner, path: str | os.PathLike[str]) -> None:
    """Write a checkpoint atomically (temporary file, fsync, rename)."""
def load_model(path: str | os.PathLike[str]) -> Learner:
    """Read a checkpoint; CheckpointError (a ValueError) if it is truncated, corrupted or of another version."""

# --- network (BeliefNetwork) ---

class BeliefQuery:
    """A prepared query, made by BeliefNetwork.query(target, observed): Bel(target) for rows of evidence on a
    fixed list of observed variables, with the names resolved once. It keeps its network alive; a change of
    the network's structure afterwards makes calling it a ValueError."""
    @property
    def target(self) -> str:
        """The name of the variable whose belief a call returns."""
    @property
    def observed(self) -> list[str]:
        """The names of the k observed variables, in the column order of the states a call takes."""
    def __call__(self, states: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """(k,) -> (card,), or (N, k) -> (N, card); integer states, -1 = unobserved."""

class BeliefNetwork:
    """A discrete Bayesian network on a polytree, solved with Pearl's lambda/pi message passing (thesis Eq.
    3.1-3.3; design.md §4.8).

    Build it with add_variable, add_edge and set_cpt; set hard or soft evidence; read belief(name) = P(name
    | evidence). A variable's CPT has the numpy shape (card of each parent in edge order..., card): the
    last axis is the variable itself and every row sums to 1; a root's CPT is its prior, shape (card,). The
    graph must stay a polytree (no loop even when directions are ignored). After compile() (implicit on the
    first query) queries allocate nothing. Every error is a ValueError saying what was wrong and what is
    allowed. Not thread-safe: one network per thread. Pickles (structure, CPTs, evidence, fast_path) to a
    network that answers bit for bit the same."""
    def __init__(self) -> None:
        """An empty network."""
    def add_variable(self, name: str, card: int) -> int:
        """Adds a variable with states 0..card-1 (card >= 1) and returns its index (variables are numbered in
        the order added). ValueError for an empty or duplicate name or card < 1."""
    def add_edge(self, parent: str, child: str) -> None:
        """Adds the edge parent -> child. The child's CPT gains a leading axis for each parent, in the order
        the edges are added, and must be set (again) afterwards. ValueError for an unknown name, a
        self-loop, a duplicate edge, or an edge that would close a directed cycle or an undirected loop."""
    def set_cpt(self, name: str, table: npt.ArrayLike) -> None:
        """Sets P(name | parents): a real array of shape (card of each parent in edge order..., card), numpy C
        order; a root takes its prior, shape (card,). Each row along the last axis must be finite, >= 0 and
        sum to 1 within 1e-9, which compile() (or the first query) checks. TypeError for a non-numeric
        array; ValueError for another shape."""
    def cpt(self, name: str) -> npt.NDArray[np.float64]:
        """A copy of the variable's CPT, float64 of shape cpt_shape(name). ValueError when it was never set."""
    def cpt_shape(self, name: str) -> tuple[int, ...]:
        """The shape its CPT must have: (card of each parent in edge order..., card), e.g. (2, 2, 2) for a
        binary variable with two binary parents, (3,) for a root with 3 states."""
    @property
    def variables(self) -> list[str]:
        """The variable names in index order (the order they were added)."""
    def __len__(self) -> int:
        """The number of variables."""
    def __contains__(self, name: str) -> bool:
        """True when a variable of that name exists."""
    def index(self, name: str) -> int:
        """The variable's index (0-based, the order added). ValueError for an unknown name, listing the known
        ones."""
    def cardinality(self, name: str) -> int:
        """The number of states of the variable. ValueError for an unknown name."""
    def parents(self, name: str) -> list[str]:
        """The variable's parents in edge order (the order of its CPT's leading axes)."""
    def children(self, name: str) -> list[str]:
        """The variable's children in the order their edges were added."""
    def compile(self) -> None:
        """Checks the structure and every CPT and preallocates the message buffers; the first query does it
        implicitly, call it to get the errors early. ValueError naming a variable whose CPT is missing or
        malformed."""
    @property
    def is_naive_bayes(self) -> bool:
        """True when the network is one root (variable 0) with every other variable a childless child of it,
        as PolicyLearner.to_network() builds; compiles the network if needed."""
    fast_path: bool
    def set_evidence(self, name: str, state: int) -> None:
        """Hard evidence: the variable is observed in `state` (0 <= state < card), replacing any earlier
        evidence on it. ValueError for an unknown name or a state out of range."""
    def set_likelihood(self, name: str, likelihood: npt.ArrayLike) -> None:
        """Soft (virtual) evidence: lambda_e(x) = likelihood[x], shape (card,), non-negative and not all zero
        (scale does not matter); replaces any earlier evidence on the variable. TypeError for a non-numeric
        array, ValueError for another shape or bad values."""
    def clear_evidence(self, name: str | None = None) -> None:
        """Removes the evidence on one variable, or on every variable when name is None (the default)."""
    def evidence(self) -> dict[str, int | npt.NDArray[np.float64]]:
        """The current evidence as a dict: name -> state (int, hard evidence) or likelihood ((card,) float64
        array, soft evidence); variables without evidence are absent."""
    def belief(self, name: str) -> npt.NDArray[np.float64]:
        """Bel(name) = P(name | evidence), float64 of shape (card,), summing to 1. ValueError for an unknown
        name, a missing CPT, or evidence of probability zero."""
    def beliefs(self) -> dict[str, npt.NDArray[np.float64]]:
        """Every variable's belief: a dict name -> (card,) float64 array (one upward and one downward pass)."""
    def query(self, target: str, observed: Sequence[str]) -> BeliefQuery:
        """A BeliefQuery for Bel(target) given evidence rows on the k variables `observed` (each listed once):
        call it with states (k,) or (N, k). Cheaper than belief_batch when called many times. ValueError
        for an unknown or repeated name."""
    def belief_batch(self, target: str, observed: Sequence[str],
                     states: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """The same as query(target, observed)(states), in one call: Bel(target) for states of shape (k,) ->
        (card,), or (N, k) -> (N, card); -1 = unobserved in that row. The network's own evidence applies to
        every row and is unchanged afterwards."""
    def to_json(self) -> str:
        """The network as JSON text: {"format": "rapidadapt-belief-network", "version": 1, "variables":
        [{"name", "card", "parents", "cpt": rows}]}, numbers written so that they read back exactly;
        evidence is not included."""
    @staticmethod
    def from_json(text: str) -> BeliefNetwork:
        """A network from to_json() text, compiled. Every variable needs its CPT. ValueError naming the
        offending field (e.g. variables[2].cpt) for malformed JSON, a wrong format or version, or a bad
        structure or table."""
    def save(self, path: Any) -> None:
        """Writes to_json() to a file (str or os.PathLike); OSError when it cannot be written."""
    @staticmethod
    def load(path: Any) -> BeliefNetwork:
        """Reads a network saved by save(); OSError when the file cannot be read, ValueError as from_json()."""
    @staticmethod
    def naive_bayes(prior: npt.ArrayLike, cpts: Sequence[npt.ArrayLike],
                    names: Sequence[str] | None = None) -> BeliefNetwork:
        """The naive-Bayes network B -> S1..Sn: prior of shape (m,), cpts a list of n arrays of shape (m,
        card_i) (row b is P(S_i | B = b)); names: n + 1 names, B's first (default 'B', 'S1', ..., 'Sn').
        ValueError for shapes that do not fit or rows that are not distributions."""


# --- world (World, sensors, arenas, teachers, rendering) ---
class ArenaFileError(OSError): ...

class Region:
    """A route annotation of an arena: a junction, a forced turn or a goal."""
    @property
    def name(self) -> str:
        """The region's name in the arena file."""
    @property
    def kind(self) -> str:  # "junction" | "turn" | "goal"
        """'junction', 'turn' or 'goal'."""
    @property
    def box(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) in metres."""
    @property
    def center(self) -> tuple[float, float]:
        """(x, y) of the box's centre in metres."""
    @property
    def turn(self) -> str | None:  # "left" | "right" for kind "turn"
        """'left' or 'right' for a forced turn, None otherwise."""
    def contains(self, x: float, y: float) -> bool:
        """True when the point (x, y) [m] is inside the box."""

class Arena:
    """Walls, obstacles, wanderers, start pose and route regions of one experiment."""
    @staticmethod
    def load(path: str) -> Arena:
        """Reads an arena JSON file."""
    @staticmethod
    def parse(text: str, source: str = "<string>") -> Arena:
        """Parses arena JSON text."""
    @staticmethod
    def find(name_or_path: str) -> Arena:
        """A built-in arena by name, or a .json file by path."""
    @property
    def name(self) -> str:
        """The arena's name (a built-in name or the file's "name")."""
    @property
    def source(self) -> str:
        """Where it was read from (a path, or the built-in name)."""
    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) in metres."""
    @property
    def start(self) -> tuple[float, float, float]:
        """The robot's start pose (x [m], y [m], theta [rad])."""
    @property
    def walls(self) -> npt.NDArray[np.float64]:
        """(n, 4) wall segments x1, y1, x2, y2 in metres."""
    @property
    def obstacles(self) -> list[npt.NDArray[np.float64]]:
        """One (k, 2) outline of x, y [m] per static obstacle."""
    @property
    def wanderers(self) -> list[dict[str, Any]]:
        """One dict per wandering robot: position (x, y) [m], heading [rad], speed [m/s], radius [m], seed,
        turn_interval [s], turn_jitter [rad], clearance [m] (0: bounces only on contact)."""
    @property
    def regions(self) -> list[Region]:
        """The route regions (list of Region)."""
    def static_segments(self) -> npt.NDArray[np.float64]:
        """(n, 4) segments x1, y1, x2, y2 [m] of the walls and the obstacles' outlines."""

def arena_names() -> list[str]:
    """Names of the built-in arenas."""
def arena_search_path() -> list[str]:
    """Folders searched for an arena by name before the compiled-in built-in ones (RAPIDADAPT_ARENA_PATH);
    empty by default."""

class Discretizer:
    """Ranges to sensor states by thresholds (state 0 = below the first)."""
    @overload
    def __init__(self, thresholds: Sequence[float] = [1.0]) -> None: ...
    @overload
    def __init__(self, per_sensor: Sequence[Sequence[float]]) -> None: ...
    def state(self, sensor: int, range: float) -> int:
        """The state of one sensor's range [m]: the number of its thresholds at or below it."""
    def states(self, ranges: Sequence[float]) -> npt.NDArray[np.int64]:
        """(n,) int64 states of n ranges [m], one per sensor."""
    def cardinality(self, sensor: int = 0) -> int:
        """How many states one sensor has (thresholds + 1)."""
    def cardinalities(self, n_sensors: int = 8) -> list[int]:
        """The cardinality of each of n sensors."""
    def thresholds(self, sensor: int = 0) -> list[float]:
        """One sensor's thresholds [m], ascending."""
    @property
    def shared(self) -> bool:
        """True when every sensor has the same thresholds."""

class SensorLayout:
    """Range sensor mounts (robot frame: x forward, y left), range, noise."""
    def __init__(self, angles_deg: Sequence[float] | None = None,
                 positions: Sequence[tuple[float, float]] | None = None, max_range: float = 5.0,
                 noise_std: float = 0.0, dropout: float = 0.0) -> None: ...
    @property
    def angles_deg(self) -> list[float]:
        """Each sensor's heading in the robot frame [deg], counter-clockwise from forward."""
    @property
    def positions(self) -> list[tuple[float, float]]:
        """Each sensor's mount (x, y) in the robot frame [m]."""
    max_range: float
    noise_std: float
    dropout: float

class WorldConfig:
    """Robot, physics and sensor settings of a World (rates in deg/s)."""
    def __init__(self, speed: float = 0.09, turn_rate_deg: float = 15.0, turn_speed: float = 0.0,
                 length: float = 0.47, width: float = 0.38, substep: float = 1.0 / 60.0,
                 velocity_iterations: int = 8, position_iterations: int = 3,
                 trail_capacity: int = 4096, sensors: SensorLayout | None = None,
                 discretizer: Discretizer | None = None) -> None: ...
    speed: float
    turn_rate_deg: float
    turn_speed: float
    length: float
    width: float
    substep: float
    velocity_iterations: int
    position_iterations: int
    trail_capacity: int
    sensors: SensorLayout
    discretizer: Discretizer

class World:
    """A top-down, zero-gravity Box2D world: an arena's walls, obstacles and wandering robots, and one
    differential-drive robot (0.47 x 0.38 m by default) with range sensors (design.md §5).

    World(arena, seed=0, config=None): arena is a built-in name (arena_names()), a path to a .json file or
    an Arena; seed drives the sensor noise and the wanderers; config a WorldConfig. The robot is commanded
    by behaviors (apply: 0 forward, 1 left, 2 right, then any add_behavior) or a raw velocity (drive), and
    advance(dt) runs dt seconds of physics in equal sub-steps of at most config.substep, then senses once:
    ranges() (n,) in metres and states() (n,) discretized. Lengths are metres, angles radians (pose) or
    degrees where the name says _deg, speeds m/s, turn rates deg/s, times seconds. One seed and the same
    calls give the same run bit for bit. Bad values raise ValueError saying what is allowed.

    Pickles (and copy.deepcopy copies) to a world with the same arena, configuration, seed, added behaviors
    and state, bit for bit: the calls since the last reset() are recorded (history_bytes, about two bytes
    per change of command) and made again on a fresh world, because Box2D's contact state cannot be set."""
    FORWARD: int
    LEFT: int
    RIGHT: int
    def __init__(self, arena: str | Any, seed: int = 0, config: WorldConfig | None = None) -> None: ...
    def reset(self, seed: int | None = None) -> None:
        """Rebuilds the world (robot at start, time 0); same seed when none is given."""
    def restart(self) -> None:
        """Episode reset: only the robot goes back to the start pose."""
    def place(self, x: float, y: float, theta: float) -> None:
        """Puts the robot at (x, y, theta [rad]), at rest."""
    def add_behavior(self, v: float, turn_rate_deg: float) -> int:
        """Adds a behavior (v m/s, turn rate deg/s); returns its index."""
    @property
    def behavior_count(self) -> int:
        """How many behaviors apply() takes (3 + added ones)."""
    def behaviors(self) -> npt.NDArray[np.float64]:
        """(n, 2) array: each behavior's v [m/s] and turn rate [deg/s]."""
    def apply(self, behavior: int) -> None:
        """Commands behavior 0 forward, 1 left, 2 right, or an added one."""
    def drive(self, v: float, turn_rate_deg: float) -> None:
        """Commands a raw velocity (v m/s, turn rate deg/s)."""
    @property
    def current_behavior(self) -> int:
        """The behavior last applied (-1 after drive() or before any command)."""
    def advance(self, dt: float) -> None:
        """Runs dt seconds of physics in equal sub-steps, then senses."""
    def sense(self) -> None:
        """Casts the rays now (advance() does it after stepping); updates ranges() and states()."""
    def ranges(self) -> npt.NDArray[np.float64]:
        """(n,) float64: each sensor's range [m] at the last sense, at most the layout's max_range."""
    def states(self) -> npt.NDArray[np.int64]:
        """(n,) int64: each sensor's discretized state at the last sense (the learner's evidence)."""
    def pose(self) -> tuple[float, float, float]:
        """(x, y, theta [rad])."""
    @property
    def time(self) -> float:
        """Simulated time since the last reset [s]."""
    @property
    def collisions(self) -> int:
        """Contacts begun since the last reset (a count)."""
    @property
    def in_contact(self) -> bool:
        """True while the robot touches something."""
    @property
    def seed(self) -> int:
        """The seed of the sensor noise and the wanderers."""
    @property
    def sensor_count(self) -> int:
        """Number of range sensors n."""
    def geometry(self) -> npt.NDArray[np.float64]:
        """(n, 4) segments x1, y1, x2, y2: walls, obstacles, then wanderers where they are now."""
    def rays(self) -> npt.NDArray[np.float64]:
        """(n, 4): each ray's origin x, y and unit direction dx, dy in world coordinates."""
    def wanderers(self) -> npt.NDArray[np.float64]:
        """(k, 3) x, y, heading."""
    def footprint(self) -> npt.NDArray[np.float64]:
        """(4, 2) corners x, y [m] of the robot's body now."""
    def trail(self) -> npt.NDArray[np.float64]:
        """(k, 2) x, y [m] of the robot's recent positions, oldest first (at most config.trail_capacity)."""
    @property
    def arena(self) -> Arena:
        """The Arena the world was built from."""
    @property
    def config(self) -> WorldConfig:
        """A copy of the configuration."""
    @property
    def discretizer(self) -> Discretizer:
        """The Discretizer of ranges() into states()."""
    @property
    def history_bytes(self) -> int:
        """Bytes the world's replay history holds now (what pickling stores besides arena, config and seed):
        about one per change of command since the last reset(), however many ticks."""
    def render(self, scale: float = 60.0, margin: int = 8, rays: bool = True, trail: bool = True,
               regions: bool = True) -> npt.NDArray[np.uint8]:
        """RGB image (H, W, 3) uint8 of arena, robot, rays and trail."""


class Policy:
    """A PolicyTeacher's policy: avoid (turn away from what is near) or approach (turn towards it). Functions
    taking a policy accept the names 'avoid' and 'approach' too.

    Members:

    avoid : Turn away from a near obstacle, else forward.

    approach : Turn towards a near obstacle, else forward."""
    avoid: Policy
    approach: Policy
    @property
    def name(self) -> str:
        """The member's name: 'avoid' or 'approach'."""
    @property
    def value(self) -> int:
        """The member's integer value: 0 avoid, 1 approach."""

class Teacher:
    """The simulated user at the joystick; subclass and define decide(t, world)."""
    def __init__(self, seed: int = 0) -> None: ...
    def decide(self, t: float, world: World) -> int | None: ...  # override in subclasses
    def command(self, t: float, world: World) -> int | None:
        """The demonstrated behavior now, or None when not teaching."""
    def episode_over(self, t: float, world: World) -> bool:
        """True when the episode has ended at time t [s] (the loop then restarts the robot); False by default."""
    def set_duty(self, period: float, on: float) -> None:
        """Teach only while t mod period < on (seconds); period 0: always (the default)."""
    def set_error_rate(self, p: float) -> None:
        """Probability in [0, 1] that a demonstration is replaced by another behavior (a noisy user)."""
    def reseed(self, seed: int) -> None:
        """Restarts the teacher's random stream (errors, choices) from seed."""
    def teaching(self, t: float) -> bool:
        """True when the duty cycle has the user teaching at time t [s]."""
    @property
    def error_rate(self) -> float:
        """See set_error_rate()."""
    @property
    def duty_period(self) -> float:
        """Duty-cycle period [s] (0: always teaching)."""
    @property
    def duty_on(self) -> float:
        """Teaching seconds at the start of each duty period."""
    @property
    def steps(self) -> int:
        """Calls of command() so far (ticks seen)."""
    @property
    def last_decision(self) -> int:
        """What the policy wanted at the last command(), teaching or not (-1: none)."""
    @property
    def last_alternative(self) -> int:
        """What the previous policy would have wanted then (-1: none)."""
    @property
    def last_demonstration(self) -> int | None:
        """The datum the last command() gave the learner, or None."""

class PreferenceTeacher(Teacher):
    """Drives the route; takes its preferred turn at junctions."""
    def __init__(self, schedule: Sequence[tuple[float, int | str]] = [(0.0, "right")],
                 episode_timeout: float = 600.0, seed: int = 0, teaches: str = "route") -> None: ...
    def preference(self, t: float) -> int:
        """The behavior the schedule prefers at time t [s]."""
    @property
    def teaches(self) -> str:
        """What is demonstrated: 'route' (every tick), 'junctions' (only in junctions) or 'stated' (the
        preference itself)."""
    @property
    def trials(self) -> int:
        """Goals reached so far."""
    @property
    def failures(self) -> int:
        """Trials that timed out (episode_timeout)."""
    @property
    def last_turn(self) -> int:
        """The behavior taken at the last junction, -1 if none yet."""
    @property
    def schedule(self) -> list[tuple[float, int]]:
        """[(time [s], behavior)]: the preference from each time on."""
    heading_tolerance_deg: float

class PolicyTeacher(Teacher):
    """avoid / approach over the range sensors, on a schedule of steps."""
    def __init__(self, schedule: Sequence[tuple[int, str | Policy]] = [(0, "avoid"), (200, "approach")],
                 near: float = 1.0, front_cone_deg: float = 20.0, seed: int = 0) -> None: ...
    def policy(self, step: int) -> str:
        """The scheduled policy ('avoid' | 'approach') at a step (a tick count)."""
    @staticmethod
    def act(policy: str | Policy, world: World, near: float = 1.0, front_cone_deg: float = 20.0) -> int:
        """The 'near' policy's behavior for the world's ranges now (near [m], front cone [deg])."""
    @staticmethod
    def act_levels(policy: str | Policy, states: ArrayLike) -> int:
        """The 'levels' policy's behavior for a discretized state (0 near, 1 mid, 2+ far), sensors +90 .. -90
        deg."""
    @property
    def near(self) -> float:
        """Range [m] below which an obstacle is near."""
    @property
    def policies(self) -> str:
        """'near' (the thesis' pair over ranges below near) or 'levels' (design.md §6.3: over >= 3 levels of
        the 8 thesis sensors)."""
    @policies.setter
    def policies(self, name: str) -> None: ...

class FunctionTeacher(Teacher):
    """A Python function f(t, world) -> int | None as teacher."""
    def __init__(self, function: Any, seed: int = 0) -> None: ...

def behavior_from_name(name: str) -> int:
    """The behavior index of 'forward' (0), 'left' (1) or 'right' (2); ValueError naming the allowed names
    otherwise."""

# --- control loop (ControlLoop, scenarios, runs) ---

class ControlLoop:
    """The fixed-rate loop: sense -> teach/learn -> infer -> act -> step (design.md §3)."""
    def __init__(self, world: World, learner: Learner | LearnerLike, teacher: Teacher,
                 rate_hz: float = 20.0, *, pacing: str = "virtual", overrun: str = "skip",
                 log_capacity: int = 4096, spin_us: float = 200.0) -> None: ...
    def run(self, seconds: float, progress: bool | None = None) -> dict[str, npt.NDArray[Any]]:
        """Runs `seconds` of simulated time; returns the log of those ticks (one numpy array per field).

        A progress bar (rapidadapt.progress) goes to stderr for long runs on a terminal (or when
        progress=True)."""
    def run_ticks(self, ticks: int) -> dict[str, npt.NDArray[Any]]:
        """Run `ticks` ticks; returns the log of those ticks, one numpy array per field."""
    def step(self) -> dict[str, npt.NDArray[Any]]:
        """One tick (for users driving their own loop); returns that tick's log row as arrays of length 1."""
    def drain(self) -> dict[str, npt.NDArray[Any]]:
        """The ticks logged since the last drain (oldest first), and clears the log."""
    @property
    def ticks(self) -> int:
        """Ticks run so far."""
    @property
    def period(self) -> float:
        """Seconds per tick, 1 / rate_hz."""
    @property
    def rate_hz(self) -> float:
        """Control rate [Hz]."""
    @property
    def pacing(self) -> str:
        """'virtual' (ticks back to back) or 'realtime' (steady-clock deadlines)."""
    @property
    def dropped(self) -> int:
        """Log rows lost because the ring buffer filled before a drain."""
    @property
    def lateness(self) -> dict[str, float]:
        """Realtime pacing: ticks, overruns, skipped, p50_us, p99_us, max_us."""
    @property
    def world(self) -> World:
        """The World the loop steps."""
    @property
    def teacher(self) -> Teacher:
        """The Teacher asked every tick."""
    def set_ask_rule(self, rule: AskRule | None) -> None:
        """Ask before every tick (None: stop asking). The log gains asked, ask_reason."""
    @property
    def ask_rule(self) -> AskRule | None:
        """The AskRule asked before every tick, or None."""

class Scenario:
    """A built-in or JSON scenario with its world, learner, teacher and loop."""
    def __init__(self, name_or_path: str, *, seed: int | None = None, duration_s: float | None = None,
                 rate_hz: float | None = None) -> None: ...
    def to_json(self) -> str:
        """The resolved scenario as JSON."""
    @staticmethod
    def from_json(text: str, source: str = "<json>") -> Scenario:
        """A scenario from JSON text (the format of the scenario files; see to_json())."""
    @property
    def loop(self) -> ControlLoop:
        """The ControlLoop built from the scenario."""
    @property
    def world(self) -> World:
        """The scenario's World."""
    @property
    def teacher(self) -> Teacher:
        """The scenario's Teacher (an AskingTeacher when the user answers only when asked)."""
    @property
    def learner(self) -> PolicyLearner | PreferenceLearner | StateLearner:
        """The learner the loop drives."""
    @property
    def name(self) -> str:
        """The scenario's name (the canonical built-in name, or the file's "name")."""
    @property
    def duration_s(self) -> float:
        """Simulated seconds a full run takes."""
    @property
    def rate_hz(self) -> float:
        """Control rate [Hz]."""
    @property
    def ask_rule(self) -> AskRule | None:
        """The scenario's ask rule (None: it does not ask)."""

def scenario_names() -> list[str]:
    """The canonical names of the built-in scenarios (lowercase words joined by '_'), as rapidadapt-run --list
    prints them. Every function taking a scenario name also accepts the '-' spelling and the old names of
    scenario_aliases()."""
def scenario_aliases() -> list[tuple[str, str]]:
    """The old scenario names still accepted, as (alias, canonical name) pairs; they are never listed as
    primary."""
def canonical_scenario_name(name: str) -> str:
    """The built-in scenario `name` stands for: itself, its '-' spelling (policy-static) or an alias
    (preference_junction); '' when it names none."""
def closest_scenario_name(name: str) -> str:
    """The built-in scenario closest to a misspelt `name` by edit distance (aliases count, the canonical name
    is returned), or '' when none is close."""
def closest_name(word: str, candidates: list[str]) -> str:
    """The candidate closest to `word` by edit distance (case-insensitive, adjacent transpositions count one),
    within max(2, len(word) // 3) edits; '' when none is that close. Both command lines use it for 'did you
    mean ...'."""

class Run:
    """A scenario run as rapidadapt-run does it: CSV log, run checkpoints, resume, summary."""
    def __init__(self, name_or_path: str, *, seed: int | None = None, duration_s: float | None = None,
                 rate_hz: float | None = None) -> None: ...
    def resume(self, checkpoint: str) -> None:
        """Continues the run saved in a run checkpoint: replays its actions, then execute() goes on from
        there."""
    def execute(self, *, log: str = "", checkpoint: str = "", checkpoint_every_s: float = 0.0) -> None:
        """Runs the rest of the scenario's duration: the tick log as CSV to `log` (appended after resume()), a
        run checkpoint to `checkpoint` at the end and every checkpoint_every_s simulated seconds ('' / 0:
        none)."""
    def save_checkpoint(self, path: str) -> None:
        """Writes a run checkpoint (resume() reads it)."""
    def summary(self) -> dict[str, Any]:
        """The run's summary as a dict (what rapidadapt-run --json prints)."""
    @property
    def ticks_done(self) -> int:
        """Ticks run so far, replayed ones included."""
    @property
    def scenario(self) -> Scenario:
        """The Scenario being run."""

# --- asking (design.md §4.12) ---

ASK_REASONS: tuple[str, ...]

class AskConfig:
    """The ask rule's gate and thresholds (design.md §4.12, learning/ask.hpp)."""
    def __init__(self, *, gate: str = "thesis", evidence: float = 3.0, tau: float = 0.95, margin: float = 0.0,
                 contradiction_ticks: int = 40, budget: float = 0.01, budget_window: int = 1000,
                 cba_confidence: float = 0.8, cba_distance: int = 1) -> None: ...
    @property
    def gate(self) -> str:
        """Which rule decides: 'thesis' (unfamiliar, ambiguous, contradicted; default), 'cba' (Chernova &
        Veloso's confidence-based autonomy), 'thrifty' (ThriftyDAgger's novelty gate) or 'never' (only logs
        the scores)."""
    @property
    def evidence(self) -> float:
        """thesis: ask as unfamiliar when the least-informed store a datum would go to holds less than this
        kept mass (>= 0; default 3)."""
    @property
    def tau(self) -> float:
        """thesis: ask as ambiguous when the degree of confidence of the best behavior is below tau, in [0, 1]
        (default 0.95; set online when budget > 0)."""
    @property
    def margin(self) -> float:
        """thesis: ask as ambiguous when the two best posteriors are within margin, in [0, 1) (default 0)."""
    @property
    def contradiction_ticks(self) -> int:
        """thesis: ticks a contradiction (the user's datum differed from the robot's choice) keeps asking in
        its state (>= 0; default 40)."""
    @property
    def budget(self) -> float:
        """thesis, thrifty: the target ask rate in [0, 0.5) (default 0.01); 0 keeps tau fixed (thesis only)."""
    @property
    def budget_window(self) -> int:
        """Ticks the online doubt quantile is taken over (>= 10; default 1000)."""
    @property
    def cba_confidence(self) -> float:
        """cba: ask when max Bel is below this, in [0, 1] (default 0.8)."""
    @property
    def cba_distance(self) -> int:
        """cba: ask when no demonstrated state lies within this Hamming distance (>= 1; default 1)."""

class AskRule:
    """Decides, before each tick's action, whether the robot asks for a demonstration."""
    def __init__(self, config: AskConfig, learner: Learner) -> None: ...
    def decide(self, learner: Learner, states: npt.ArrayLike | None = None) -> dict[str, Any]:
        """Ask or not now: {'ask', 'reason', 'doubt'} (reason: none, unfamiliar, ambiguous, contradicted)."""
    def observe(self, learner: Learner, states: npt.ArrayLike | None, predicted: int, datum: int | None) -> None:
        """After the tick: the user gave datum (None: nothing) where the robot would have chosen predicted."""
    @property
    def config(self) -> AskConfig:
        """The AskConfig it was built with."""
    @property
    def ticks(self) -> int:
        """Ticks observed so far (observe() calls)."""
    @property
    def doubt_threshold(self) -> float:
        """Budget mode: the doubt above which it asks now (NaN before the window fills)."""
    def state_json(self) -> str:
        """Everything decide() and observe() depend on (tick count, contradictions, the doubt window,
        demonstrated states) as JSON text: what a run checkpoint stores."""
    def restore_state(self, text: str) -> None:
        """Restores a state_json() of a rule with the same config and learner sizes; ValueError naming the
        field that does not fit."""

class AskingTeacher(Teacher):
    """A user who answers only when the robot asks, after a delay, and optionally corrects wrong robot actions
    unasked (design.md §4.12)."""
    def __init__(self, base: Teacher, response_delay_s: float = 0.0, correction: float = 0.0, seed: int = 0) -> None: ...
    def robot_request(self, asked: bool, robot_choice: int) -> None:
        """Before command(): whether the robot asks on this tick and the behavior it would choose itself (the
        loop calls it every tick). A new request is answered response_delay_s [s] later."""
    @property
    def base(self) -> Teacher:
        """The wrapped teacher, which goes on deciding every tick."""
    @property
    def response_delay_s(self) -> float:
        """Seconds from a request to the user's answer (>= 0)."""
    @property
    def correction(self) -> float:
        """Probability in [0, 1] that the user steps in unasked when the robot is about to do something other
        than what the base would demonstrate."""
    @property
    def answered(self) -> bool:
        """True when the last command() answered a request."""
    @property
    def corrected(self) -> bool:
        """True when the last command() was an unasked correction."""
    @property
    def requests(self) -> int:
        """Requests opened so far (a run of asking ticks counts once)."""

# --- bench timing kernels ---


"""The configuration schema: every key's type, range, default and meaning, in one place.

Each config group is a pydantic model. ``aff.config`` registers the models' defaults as
the Hydra config groups (``sim: default`` and so on), so ``conf/`` holds only the
defaults list and the experiment files, and checks every composed configuration against
these models. Checks that relate several keys live in ``aff.config`` as code.

Units: lengths in metres, times in seconds, angles in degrees unless a name says
otherwise. Table frame: origin on the table top in front of the robot, x away from the
robot, y to its left, z up.

Keys marked ``runtime`` change how a job runs, not what it writes (a zstd level, a batch
size, a port): they are left out of the hashes that decide whether a job reruns.

Light on purpose: the Snakefile imports this at parse time (no torch, sklearn, pgmpy).
"""

from __future__ import annotations

import functools
from typing import Annotated, Any, Literal, Optional, Union, get_args, get_origin

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from aff.data.camera_model import MODELS
from aff.data.shards import ACTIONS, OBJECT_TYPES
from aff.learn.nodes import default_order

RUNTIME = {"runtime": True}


def ref(key: str) -> Any:
    """A default that is another key's value (an OmegaConf interpolation, resolved before checking)."""
    return "${" + key + "}"


def _distinct(items: list) -> list:
    if len(set(map(repr, items))) != len(items):
        raise ValueError("each item at most once")
    return items


class Section(BaseModel):
    """A config group: unknown keys are errors, values are not coerced (3.0 is no integer), and
    a number is finite (an infinite bound or rate passes every range check, then fails a job)."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, use_attribute_docstrings=True,
                              allow_inf_nan=False)


Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Probability = Annotated[float, Field(ge=0, le=1)]
Threshold = Annotated[float, Field(ge=0, lt=1)]
Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
ObjectType = Literal[OBJECT_TYPES]  # type: ignore[valid-type]
Action = Literal[ACTIONS]  # type: ignore[valid-type]
GoalKind = Literal["left", "right", "farther", "lifted", "gone"]
GOAL_KINDS: tuple[str, ...] = get_args(GoalKind)
PlanModel = Literal["paper", "conditioned", "local", "particles", "boosted"]
PLAN_MODELS: tuple[str, ...] = get_args(PlanModel)
# the plan models that count the `plan.neighbours` nearest train interactions of the same action
LOCAL_MODELS: tuple[str, ...] = ("local", "particles", "boosted")
# the plan models whose branches include the `plan.particles` nearest neighbours' own effects
PARTICLE_MODELS: tuple[str, ...] = ("particles", "boosted")


def distinct_list(item: Any, min_length: int = 1) -> Any:
    """A list of at least ``min_length`` items of type ``item``, none twice."""
    return Annotated[list[item], Field(min_length=min_length), AfterValidator(_distinct)]


# --- sim: the simulated robot world (aff.sim) ----------------------------------------------

class Physics(Section):
    time_step: Annotated[float, Field(gt=0, le=0.02)] = 0.008333333
    """physics step (1/120 s)"""
    solver_iterations: Annotated[int, Field(ge=1)] = 50
    """constraint solver iterations per step"""
    steps_per_control: Annotated[int, Field(ge=1)] = 2
    """physics steps per IK update of the motor targets while the hand moves"""
    gravity: NonNegative = 9.81
    """m/s^2, pointing down"""


class Table(Section):
    """Table top extent in the table frame; nothing under it, so a fallen object leaves the view."""

    x_min: float = -0.65
    x_max: float = 0.30
    y_min: float = -0.40
    y_max: float = 0.40
    thickness: Positive = 0.05
    lateral_friction: NonNegative = 0.5


class Robot(Section):
    base_x: float = -0.52
    """Panda base on the table top, facing +x"""
    base_y: float = 0.0
    """lateral position of the base"""
    retract_joints: Annotated[list[float], Field(min_length=7, max_length=7)] = [
        0.0, -1.76, 0.0, -3.0, 0.0, 2.2, 0.785]
    """joint angles (rad) of the retracted arm: folded up over its base with the hand tipped up
    and back, out of the default camera's view (tests/test_sim_camera.py checks it); a camera
    that sees it gets it drawn and masked in every image"""
    max_joint_force: Positive = 200.0
    """N (N m for revolute joints) the arm's motors may apply"""
    finger_force: Positive = 40.0
    """N each finger closes with"""


class SpawnArea(Section):
    """Object centres are drawn uniformly in this rectangle (inside the table)."""

    x_min: float = -0.10
    x_max: float = 0.10
    y_min: float = -0.14
    y_max: float = 0.14
    cylinder_lying_probability: Probability = 0.5
    """probability that a cylinder lies on its side instead of standing"""


class ActionParams(Section):
    hand_speed: Positive = 0.40
    """m/s of the hand during approach and push"""
    push_distance: Positive = 0.10
    """hand travel past first contact, towards the object's centre"""
    approach_gap: NonNegative = 0.05
    """clearance between the hand and the object's bounding box at the start"""
    push_height_max: Positive = 0.06
    """push no higher than this above the table (fingers, not wrist)"""
    lift_height: Positive = 0.12
    """vertical lift after grasping"""
    grasp_height_max: Positive = 0.05
    """grasp no higher than this above the table"""
    grasp_depth: Positive = 0.035
    """fingers close at most this far below the object's top (palm clear)"""
    grasp_close_time: Positive = 0.3
    """time the fingers take to close"""
    retract_back: NonNegative = 0.05
    """hand backs off this far along the push before the arm retracts"""


class Settle(Section):
    """After an action the scene settles until the object is still or gone (or max_time)."""

    max_time: Positive = 3.0
    linear_velocity_tol: Positive = 0.005
    """m/s"""
    angular_velocity_tol: Positive = 0.05
    """rad/s"""
    still_steps: Annotated[int, Field(ge=1)] = 5
    """consecutive still steps that count as settled"""
    spawn_steps: Annotated[int, Field(ge=0)] = 10
    """steps after spawning (objects are spawned resting)"""
    fallen_z: Annotated[float, Field(le=0)] = -0.6
    """below this the object has left the table for good"""


class Camera(Section):
    model: Literal[MODELS] = "pinhole"  # type: ignore[valid-type]
    """pinhole (tiny-renderer depth buffer, fast) or equiangular (ray casting, the paper's array)"""
    width: Annotated[int, Field(ge=1)] = 176
    """image columns"""
    height: Annotated[int, Field(ge=1)] = 144
    """image rows"""
    angular_resolution_deg: Annotated[float, Field(gt=0, le=10)] = 0.23
    """angle between neighbouring pixels at the image centre"""
    position: Vector3 = [-0.73, -0.77, 0.63]
    """Camera centre, table frame: on the robot's side of the table, behind and to the right of
    the workspace, along the lift's back-right approach diagonal, 28 deg above the table, 1.24 m
    from the target. From there the arm, which reaches in from its base at y = 0, and the
    hand's palm, above the object, do not hide a lifted object (its fingers sit left and right
    of it in the image), and the region x -0.17..0.27, y -0.28..0.28, z 0..0.22 (every spawn
    place, pushed 0.1 m, and a lifted small object) lies at least 6 pixels inside the image."""
    target: Vector3 = [0.04, 0.0, 0.05]
    """the point the camera looks at"""
    near: Positive = 0.1
    """closest range the camera senses"""
    far: Positive = 3.0
    """farthest range; rays that hit nothing nearer are invalid pixels"""
    noise_variance_cm2: NonNegative = 0.2
    """zero-mean Gaussian range noise; the paper's variance 0.2, read as cm^2 (sigma = 4.5 mm)"""


class Sim(Section):
    n_shards: Annotated[int, Field(ge=1)] = 42
    """simulation jobs (one Parquet shard each)"""
    interactions_per_shard: Annotated[int, Field(ge=1)] = 1000
    """interactions per shard; the paper has about 42,000 in all (10,500 per action)"""
    shard: Optional[Annotated[int, Field(ge=0)]] = Field(None, json_schema_extra=RUNTIME)
    """which shard a job simulates: null = all shards in turn (python -m aff.apps.simulate sim.shard=3)"""
    objects: distinct_list(ObjectType) = list(OBJECT_TYPES)
    """object types drawn in turn in each shard, in a shuffled order: each as often, but the first
    (interactions_per_shard mod their number) once more per shard (the paper run: 6,006
    interactions each, the pitcher 5,964)"""
    actions: distinct_list(Action) = list(ACTIONS)
    """actions drawn in turn in each shard, as the objects are (the paper run: 10,500 each)"""
    physics: Physics = Physics()
    table: Table = Table()
    robot: Robot = Robot()
    workspace: SpawnArea = SpawnArea()
    actions_params: ActionParams = ActionParams()
    settle: Settle = Settle()
    camera: Camera = Camera()
    compression_level: Annotated[int, Field(ge=1, le=22)] = Field(3, json_schema_extra=RUNTIME)
    """zstd level for the shard's Parquet file (range images dominate its size). Level 3 writes in
    half the time of level 9 for 4 % more bytes (benchmarks/bench_sim.py); the data are the same."""


# --- perception: range images -> the paper's 43 features (aff.perception) -------------------

class Workspace(Section):
    """Segmentation box: the object is whatever a ray hits inside it, at least table_margin above
    the table plane. Defaults to the simulator's table top, high enough for a lifted object."""

    x_min: float = ref("sim.table.x_min")
    x_max: float = ref("sim.table.x_max")
    y_min: float = ref("sim.table.y_min")
    y_max: float = ref("sim.table.y_max")
    z_max: float = 0.60


def _odd(n: int) -> int:
    if n % 2 != 1:
        raise ValueError("an odd window side (1 = off)")
    return n


OddWindow = Annotated[int, Field(ge=1), AfterValidator(_odd)]


class Perception(Section):
    table_margin: NonNegative = 0.01
    """points less than this above the table plane are table, not object"""
    workspace: Workspace = Workspace()
    edge_width: Annotated[int, Field(ge=0)] = 2
    """object pixels within this many pixels of its edge are removed (0 = keep all); 2 = the 5x5
    median's radius, so no kept pixel's value is a mixed edge pixel's"""
    median_size: OddWindow = 5
    """noise reduction (paper, section 3): median, then Gaussian; odd window sides, 1 = off"""
    gaussian_size: OddWindow = 5
    """Gaussian window side, 1 = off"""
    gaussian_sigma: Positive = 1.0
    """Gaussian standard deviation, pixels"""
    normal_neighbor: Annotated[int, Field(ge=1)] = 2
    """n of eq. (1): the normal at a pixel uses the pixels n rows above and n columns left"""
    n_bins: Annotated[int, Field(ge=1)] = 18
    """histogram bins per angle: polar over [0, 90] deg, azimuth over [0, 180] deg"""
    min_pixels: Annotated[int, Field(ge=1)] = 20
    """visibility is 1 when at least this many object pixels remain after edge removal"""
    test_fraction: Annotated[float, Field(gt=0, lt=1)] = 0.1
    """fraction of interactions in the test split, stratified by action and object type"""
    batch_size: Annotated[int, Field(ge=1)] = Field(512, json_schema_extra=RUNTIME)
    """interactions decoded and featurized at once (about 0.5 MB each); large batches let images
    of similar object size share a crop size (faster)"""


# --- learning (aff.learn) -------------------------------------------------------------------

class Inputs(Section):
    """What learning, evaluation and planning read of each interaction's 43 features."""

    object_set: Literal["all", "shape", "no_position"] = "all"
    """object features: all 43 | shape: visibility and the 36 angle histograms | no_position:
    visibility, the object's size along x, y and z (its extents, not where it is) and the 36
    angle histograms"""
    vanished_effect: Literal["zeros", "no_shape", "visibility_only"] = "zeros"
    """the effect of an object the final image does not see. zeros: the features contract (final
    features 0, so the effect is minus the initial features); no_shape: its 36 shape entries are
    0, so it carries the visibility and position change; visibility_only: every entry but the
    visibility change is 0 (the position change leaks the initial position too)"""



class Autoencoder(Section):
    """On the initial object features (paper section 3): the encoder halves the width layer by
    layer (floor) while the half stays above the bottleneck, then the bottleneck; the decoder
    mirrors it. 43 features, bottleneck 3: 43-21-10-5-3-5-10-21-43."""

    bottleneck: Annotated[int, Field(ge=1)] = 3
    activation: Literal["relu", "tanh", "elu", "sigmoid"] = "elu"
    """hidden layers (bottleneck and output are linear); relu let the bottleneck-4 net die at paper
    scale, seed 0: its validation loss stuck at 1.0, the mean's"""
    optimizer: Literal["adam", "sgd"] = "adam"
    lr: Positive = 0.001
    weight_decay: NonNegative = 0.0
    batch_size: Annotated[int, Field(ge=1)] = 256
    max_epochs: Annotated[int, Field(ge=1)] = 300
    patience: Annotated[int, Field(ge=1)] = 15
    """early stopping on a validation part of the train split; the best epoch's weights are kept"""
    min_delta: NonNegative = 0.0
    val_fraction: Annotated[float, Field(gt=0, le=0.5)] = 0.1
    seed: Annotated[int, Field(ge=0)] = ref("learn_seed")


class Cluster(Section):
    """K-means categories (paper section 4.2)."""

    object_k: Annotated[int, Field(ge=2)] = 7
    """object categories, in the object space below (7 object types)"""
    effect_k: Annotated[int, Field(ge=2)] = 5
    """effect categories, on the 7 non-shape effect features (standardised on train)"""
    space: Literal["ae", "pca", "raw"] = "ae"
    """object space: ae latent | pca (as many dimensions as ae.bottleneck) | raw standardised features"""
    standardize: bool = False
    """standardise the object space (train mean and sd per axis) before K-means: without it a
    few outliers that stretch one latent axis dominate the distances"""
    n_init: Annotated[int, Field(ge=1)] = 10
    max_iter: Annotated[int, Field(ge=1)] = 300
    seed: Annotated[int, Field(ge=0)] = ref("learn_seed")


Estimator = Literal["mle", "bayes"]
PriorType = Literal["BDeu", "dirichlet", "K2"]
ESTIMATORS: tuple[str, ...] = get_args(Estimator)
PRIOR_TYPES: tuple[str, ...] = get_args(PriorType)


StructureName = Literal["fixed", "hill_climb", "pc"]
STRUCTURES: tuple[str, ...] = get_args(StructureName)
Score = Literal["bic", "k2", "bdeu"]
Edge = Annotated[list[str], Field(min_length=2, max_length=2)]


def _increasing(edges: list[float]) -> list[float]:
    if any(b <= a for a, b in zip(edges, edges[1:])):
        raise ValueError("strictly increasing bin edges")
    return edges


class FactoredNodes(Section):
    """How the factored network's nodes (aff.learn.nodes) are made discrete from the features
    (aff.learn.factored); every model is fitted on the train split."""

    shape_k: Annotated[int, Field(ge=2)] = 5
    """shape categories: K-means on the 36 initial angle-histogram features, standardised (not
    the sweep's object categories, which see the position too)"""
    shape_change_k: Annotated[int, Field(ge=2)] = 4
    """shape-change categories: K-means on the 36 effect angle-histogram features of the rows
    whose object stays in view, standardised; a vanished object is a state of its own"""
    position_bins: Annotated[int, Field(ge=2)] = 3
    """the initial centre's x and y: this many equal-frequency bins (train quantiles)"""
    displacement_edges: Annotated[list[float], Field(min_length=1), AfterValidator(_increasing)] = [
        -0.05, -0.01, 0.01, 0.05]
    """bin edges (m) of the change of the object's centre along x, y and z (n edges: n + 1
    bins, and a last state for a vanished object). A push moves an object about 10 cm, a lift
    12 cm; +-1 cm is "did not move" under the camera's noise"""


class StructureSearch(Section):
    """Structure learning over the factored network's nodes (``bn.structure`` hill_climb or pc).
    A white-listed edge is always in the graph, a black-listed one never (bnlearn's meaning);
    ``order`` is a list of tiers: no edge points from a later tier to an earlier one."""

    score: Score = "bic"
    """hill_climb: bic (BIC, as Montesano et al. 2008 and Salvi et al. 2012) | k2 | bdeu
    (bn.equivalent_sample_size)"""
    max_indegree: Optional[Annotated[int, Field(ge=1)]] = 4
    """hill_climb: at most this many parents per node (null: no limit)"""
    significance: Annotated[float, Field(gt=0, lt=1)] = 0.01
    """pc: chi-square independence tests at this level"""
    max_cond_vars: Annotated[int, Field(ge=0)] = 3
    """pc: largest conditioning set tested"""
    white_list: list[Edge] = []
    """[parent, child] edges every structure contains (the fixed graph too)"""
    black_list: list[Edge] = []
    """[parent, child] edges no structure contains (the fixed graph too)"""
    order: list[Annotated[list[str], Field(min_length=1)]] = default_order()
    """tiers of nodes, naming every node once; [] = no order. Default: the action and object nodes
    first, the effect nodes last (an effect cannot cause the object)"""


class BayesNet(Section):
    """The Bayesian network O -> E <- A (pgmpy DiscreteBayesianNetwork), and the factored
    network whose structure is learned beside it (aff.learn.structure)."""

    estimator: Estimator = "bayes"
    prior_type: PriorType = "BDeu"
    """bayes only: BDeu (equivalent_sample_size) | dirichlet (pseudo_count) | K2 (all 1)"""
    equivalent_sample_size: Positive = 5
    pseudo_count: Positive = 1.0
    structure: StructureName = "fixed"
    """the factored network's graph. fixed: every object node and the action a parent of every
    effect node (the paper's O -> E <- A, split into nodes); hill_climb: pgmpy's HillClimbSearch
    (bn.search.score); pc: pgmpy's PC (constraint-based). A learn_structure job is told its own"""
    structures: distinct_list(StructureName) = list(STRUCTURES)
    """the structures the pipeline learns and compares side by side (results/<exp>/structure/)"""
    nodes: FactoredNodes = FactoredNodes()
    search: StructureSearch = StructureSearch()


class Svm(Section):
    """SVM baselines of [29]: standardised inputs (train statistics) + exact scikit-learn SVC."""

    kernel: Literal["rbf", "poly", "sigmoid", "linear"] = "rbf"
    C: Positive = 1.0
    gamma: Literal["scale"] | Positive = "scale"
    """'scale' (1 / (n_inputs * input variance), as in SVC) or a number > 0"""
    max_train_rows: Optional[Annotated[int, Field(ge=10)]] = 16000
    """SVC costs about quadratic time in the rows (about 1 min per model on 38,000 rows), so each
    baseline trains on a stratified random subsample of at most this many train rows (null = all);
    benchmarks/bench_svm.py prints its test accuracy against all rows"""
    seed: Annotated[int, Field(ge=0)] = ref("learn_seed")


# --- evaluation, sweep, planning, tracking --------------------------------------------------

class Eval(Section):
    """Evaluation on the test split (the paper's sections 4.3-4.4)."""

    thresholds: distinct_list(Threshold) = [0.33, 0.25, 0.15, 0.0]
    """Table 2: sets of outputs with p(x) > t, for effect, object and action prediction"""
    tuple_thresholds: distinct_list(Threshold) = [0.33, 0.25, 0.18]
    """Table 3: (action, object) tuples with p(a, o | e) > t, given only the effect"""
    missing_thresholds: distinct_list(Threshold) = [0.3, 0.25]
    """Table 5: effect sets from the action alone / the object alone with p(e | .) > t"""
    curve_points: Annotated[int, Field(ge=2)] = 51
    """threshold curves (figure): this many evenly spaced thresholds in [0, 1)"""
    calibration_bins: Annotated[int, Field(ge=1)] = 10
    """expected calibration error: equal-width bins of top-1 confidence"""
    log_loss_eps: Annotated[float, Field(gt=0, le=0.5)] = 1.0e-12
    """probabilities are clipped to at least this before the log in the log-loss"""
    latent_views: Annotated[list[Annotated[list[float], Field(min_length=2, max_length=2)]],
                            Field(min_length=1)] = [[30, 45], [30, 135], [80, 0], [0, 90]]
    """Fig. 5: latent space seen from these [elevation, azimuth] angles (degrees)"""
    max_plot_points: Annotated[int, Field(ge=10)] = 4000
    """scatter plots draw at most this many points (a seeded random subset)"""


class SweepPoint(Section):
    """One point of the sweep grid: object categories x autoencoder bottleneck size."""

    object_k: Annotated[int, Field(ge=2)] = 7
    bottleneck: Annotated[int, Field(ge=1)] = 3


class Sweep(Section):
    """The grid of sweep points: every object_k x bottleneck pair is one point
    (results/<exp>/sweep/object_k~K/bottleneck~B/, one MLflow run each)."""

    object_k: distinct_list(Annotated[int, Field(ge=2)]) = [5, 7, 9]
    bottleneck: distinct_list(Annotated[int, Field(ge=1)]) = [2, 3, 4]
    reference: SweepPoint = SweepPoint()
    """the paper's point (section 4.2: K = 7, a 3-d latent space), which the report sets beside
    the paper's numbers; must be on the grid"""


class Plan(Section):
    """Planning with the learned affordances, checked in the simulator."""

    object_k: Annotated[int, Field(ge=2)] = ref("sweep.reference.object_k")
    """the sweep point whose categories and network the planner uses: by default the paper's"""
    bottleneck: Annotated[int, Field(ge=1)] = ref("sweep.reference.bottleneck")
    goals: distinct_list(GoalKind) = list(GOAL_KINDS)
    """goal regions relative to the object's first perceived state: left / right / farther: centre
    moved at least distance_m to the robot's left / right / away from it; lifted: bottom at least
    lift_m higher; gone: no longer visible"""
    distance_m: Positive = 0.15
    """one push moves an object about 10 cm (sim.actions_params.push_distance): two are needed"""
    lift_m: Positive = 0.05
    visible_min: Annotated[float, Field(gt=0, le=1)] = 0.5
    """a state counts as "object visible" when its visibility feature is at least this"""
    depth: Annotated[int, Field(ge=1)] = 3
    """longest plan searched, and the most actions an episode may execute. The oracle tries up to
    every sequence of this many actions on each scene, so each level more multiplies its cost by
    up to len(sim.actions) (the paper run's oracle took 72–121 s at 3)"""
    threshold: Probability = 0.15
    """search pruning: only (action, effect) branches with p(e | o, a) > threshold are expanded;
    `threshold` is used in the closed loop, `thresholds` for the search statistics"""
    thresholds: distinct_list(Probability) = [0.0, 0.15, 0.25, 0.33]
    search_states: Annotated[int, Field(ge=1)] = 200
    """test-split start states per goal for the search statistics (no simulation): at most this
    many, all the test rows where there are fewer (the table's ``states`` column says how many)"""
    episodes: Annotated[int, Field(ge=1)] = 50
    """closed-loop episodes per goal and policy, each on a fresh random scene"""
    replan: bool = True
    """re-plan from the perceived state after every executed action; else open loop: the first
    plan is executed to its end and the episode ends there (the goal judged after each action)"""
    discount: Annotated[float, Field(gt=0, le=1)] = 0.9
    """every model but paper: action sequences are ranked by their success probability with the
    mass that reaches the goal at step d weighted discount^(d - 1), so that a longer sequence wins
    only by a clear margin (a goal reached sooner leaves actions to re-plan with when the model was
    wrong); 1 ranks by the success probability alone. Chosen on the selection scenes
    (docs/planning-measurements.md, "Sequences ranked with a discount per step")"""
    models: distinct_list(PlanModel) = ["paper", "boosted"]
    """one-step models the network and SVM policies plan with, side by side (aff.plan.model).
    paper: as in [29], a branch adds its effect category's mean effect, and the search follows
    the most probable branch sequence, pruned at `threshold`; conditioned: the mean effect of
    the (object category, action, effect category), the object keeps its category along a
    predicted path, an object predicted beyond where objects were seen on the table (the train
    split's perceived centres) is gone, and the plan is
    the action sequence most likely to reach the goal over every branch; local: the conditioned
    model, with each branch's next state and p(e | state, a) from the `neighbours` train
    interactions of the action nearest the state (the network's p(e | o, a) as a prior worth
    `prior_weight` of them); particles: the local model, with each effect category's branch
    split into the `particles` nearest of those neighbours, each a branch to where its own
    effect takes the state; boosted: the particles model, with p(e | state, a) of the
    `boosted_actions` from gradient-boosted trees over the start state in place of the
    neighbours' counts (the network's prior as before). The first model also gives the search
    statistics. By default the paper's model and boosted, measured against particles on the
    selection scenes and the closed loop's (docs/planning-measurements.md, "Gradient-boosted
    trees for the lift"); conditioned, local and particles, which boosted extends, on request."""
    min_branch_count: Annotated[int, Field(ge=1)] = 20
    """conditioned, local and particles: an (object category, action, effect category) needs this many train
    interactions for a mean effect of its own, else (action, effect category)'s is used"""
    neighbours: Annotated[int, Field(ge=1)] = 30
    """local and particles: the train interactions of each action whose start states lie nearest the state
    (standardised features); a branch's next state adds the mean effect of those of them that
    ended in its effect category, and its probability counts them (prior_weight)"""
    prior_weight: Annotated[float, Field(ge=0)] = 10.0
    """local, particles and boosted: the network's p(e | o, a) counts as this many neighbours: p(e | state, a) =
    (prior_weight p(e | o, a) + neighbours with e) / (prior_weight + neighbours)"""
    particles: Annotated[int, Field(ge=1)] = 5
    """particles: this many of the nearest `neighbours` (at most all of them) are branches of
    their own, each with the next state its own effect gives and an equal share of its effect
    category's probability (a category none of them ended in keeps its local branch), so that a
    second action is judged from where single pushes took similar objects, not from their mean"""
    boosted_actions: distinct_list(Action) = ["lift"]
    """boosted: the actions whose p(e | state, a) comes from gradient-boosted trees (one per action,
    fitted on the train split when the plan job starts); the lift, whose outcome turns on how an
    object is turned, where the neighbours' counts do well for the pushes
    (docs/planning-measurements.md, "Trees for the three actions where they predict better")"""


def absolute_store(uri: str) -> str:
    """A tracking URI, refused where it names its SQLite file by a relative path (or none):
    SQLAlchemy reads sqlite:///rel.db from the working directory, so the jobs of one run could
    log to stores of their own."""
    if uri.startswith("sqlite:") and not uri.startswith("sqlite:////"):
        raise ValueError("an absolute SQLite path, sqlite:////abs/path/mlflow.db")
    return uri


class Tracking(Section):
    """MLflow. uri null: the SQLite store mlflow.db in the working directory (Snakemake's: the
    project root, or the folder --directory names); MLFLOW_TRACKING_URI overrides it, and a uri
    given here overrides both."""

    uri: Optional[Annotated[str, Field(min_length=1, pattern="://"), AfterValidator(absolute_store)]] = None
    """an absolute URI (sqlite:////abs/path/mlflow.db): a relative one would depend on the
    working directory"""
    artifact_root: Optional[Annotated[str, Field(min_length=1, pattern="^/|://")]] = None
    """artifact folder for new MLflow experiments (an absolute path or a URI); null: mlartifacts/
    beside the SQLite file"""
    enabled: bool = True
    """false: evaluate and summarize without logging to MLflow"""
    ui_host: Annotated[str, Field(min_length=1)] = Field("127.0.0.1", json_schema_extra=RUNTIME)
    """python -m aff.apps.track_ui serves the MLflow UI over the store above on this address"""
    ui_port: Annotated[int, Field(ge=1, le=65535)] = Field(5000, json_schema_extra=RUNTIME)


class Paths(Section):
    """Where results go: results/<exp_name>/ below the working directory (the project root
    under Snakemake)."""

    results: Annotated[str, Field(min_length=1)] = "results"


# --- dataset: recorded interactions of a robot, imported (aff.datasets) -----------------------

Name = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")]
Column = Annotated[str, Field(min_length=1)]
# column names of the canonical table that no descriptor group or node may take
RESERVED_NAMES = ("trial", "group", "fold", "view", "action", "effect")


class TableFile(Section):
    """A delimited text file of the dataset, below ``dataset.dir``."""

    file: Annotated[str, Field(min_length=1)]
    delimiter: Annotated[str, Field(min_length=1, max_length=1)] = ","
    """one character; "\\t" in YAML double quotes for a tab"""
    header: Union[Literal[True], Annotated[list[Column], Field(min_length=1), AfterValidator(_distinct)]] = True
    """true: the first line names the columns; a list: the file has no header line and these are
    its columns, in order"""


class DescriptorTable(TableFile):
    """A table of descriptors, one or more rows (views) per entity."""

    key: Column
    """its column naming the entity a row describes"""


class DescriptorGroup(Section):
    """One descriptor group: one node of the network (e.g. the hand, the object)."""

    columns: distinct_list(Column)
    """its descriptor columns, of the trial table or of ``table``"""
    table: Optional[DescriptorTable] = None
    """null: the columns are the trial table's; else joined from this table, matching the trial
    column ``entity`` to the table's ``key``"""
    entity: Optional[Column] = None
    """with ``table``: the trial table's column naming the entity (not ``on``: YAML reads that as true)"""
    views: Literal["mean", "rows"] = "mean"
    """several rows of ``table`` per entity: mean: averaged into one; rows: each kept as a row of
    its own (with two such groups, every combination of their views), all in the trial's fold"""


class ActionColumn(Section):
    column: Column
    """the trial table's column naming the action"""
    values: distinct_list(Annotated[str, Field(min_length=1)], min_length=2)
    """every action the table may hold; the network's action states, in this order"""


class _NodeStates(Section):
    columns: Optional[distinct_list(Name)] = None
    """effect nodes: the effect columns (``dataset.effects``) the node is made of; descriptor
    nodes: null (their group's columns)"""


class CategoricalNode(_NodeStates):
    method: Literal["categorical"]
    """the one column's distinct values are the states (sorted)"""


class KMeansNode(_NodeStates):
    method: Literal["kmeans"]
    """K-means on the columns standardised with the train rows' mean and sd (the paper's way);
    cluster.n_init and cluster.max_iter"""
    k: Annotated[int, Field(ge=2)]


class PcaBinsNode(_NodeStates):
    method: Literal["pca_bins"]
    """PCA of the standardised columns to ``components`` axes, each cut into ``bins``
    equal-frequency bins of the train rows; a state per combination"""
    components: Annotated[int, Field(ge=1)]
    bins: Annotated[int, Field(ge=2)]


class BinsNode(_NodeStates):
    method: Literal["bins"]
    """fixed bins of each column at ``edges`` (n edges: n + 1 bins; a value on an edge goes to the
    bin above); a state per combination of the columns' bins"""
    edges: Annotated[list[float], Field(min_length=1), AfterValidator(_increasing)]


NodeStates = Annotated[Union[CategoricalNode, KMeansNode, PcaBinsNode, BinsNode], Field(discriminator="method")]


class Dataset(Section):
    """An external interaction table (``conf/dataset/<name>.yaml``, selected with
    ``snakemake --config dataset=<name>``): where its files are, what each column is, and how each
    network node's states are made. The network is the descriptor groups + the action -> the effect
    nodes (``bn.structure``); it is scored by grouped k-fold cross-validation."""

    dir: Annotated[str, Field(min_length=1)]
    """the folder holding the dataset's files (relative: to the working directory, the project root
    under the README's commands). Like paths.results it says where, so an override of it names no
    variant, and every job of the run is told it"""
    trials: TableFile
    """one row per trial"""
    group: Annotated[list[Column], AfterValidator(_distinct)] = []
    """the trial columns whose values together name a trial's group: no group is in two folds;
    [] = every trial its own group (its view rows stay together)"""
    action: ActionColumn
    descriptors: Annotated[dict[Name, DescriptorGroup], Field(min_length=1)]
    """descriptor group (a node) -> where its columns come from"""
    effects: Annotated[dict[Name, Union[Column, Annotated[list[Column], Field(min_length=2, max_length=2)]]],
                       Field(min_length=1)]
    """effect column -> the trial column holding it, or [final, initial]: final - initial"""
    nodes: Annotated[dict[Name, NodeStates], Field(min_length=2)]
    """network node -> how its states are made, fitted on each fold's train rows: one per descriptor
    group (same name), and one or more effect nodes"""
    folds: Annotated[int, Field(ge=2)] = 5
    """grouped k-fold cross-validation: the groups are dealt into this many folds"""
    fold: Optional[Annotated[int, Field(ge=0)]] = None
    """the fold a dataset_fold job tests on (its rule sets it)"""


# The config groups, in the order of conf/config.yaml's defaults list.
GROUPS: dict[str, type[Section]] = {
    "sim": Sim, "perception": Perception, "inputs": Inputs, "ae": Autoencoder, "cluster": Cluster, "bn": BayesNet,
    "svm": Svm, "eval": Eval, "sweep": Sweep, "plan": Plan, "tracking": Tracking,
}


class Root(Section):
    """The whole configuration (Hydra's own ``hydra`` node removed)."""

    exp_name: Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")]
    """name of the experiment: outputs go to results/<exp_name>/ (set by the experiment file)"""
    seed: Annotated[int, Field(ge=0)] = 0
    """master seed: every random choice of every stage derives from it"""
    learn_seed: Annotated[int, Field(ge=0)] = ref("seed")
    """seed of learning alone (autoencoder initialisation, K-means initialisation, the SVM
    subsample): a study replicates it over its seeds on the same data"""
    paths: Paths = Paths()
    sim: Sim
    perception: Perception
    inputs: Inputs
    ae: Autoencoder
    cluster: Cluster
    bn: BayesNet
    svm: Svm
    eval: Eval
    sweep: Sweep
    plan: Plan
    tracking: Tracking
    dataset: Optional[Dataset] = None
    """an imported dataset's contract (conf/dataset/); null for the simulated experiments"""


def _two_categories_or_more(point: list[int]) -> list[int]:
    if point[0] < 2:  # as sweep.object_k: one category would tell the objects nothing
        raise ValueError("object_k, its first number, of 2 or more")
    return point


class Study(Section):
    """A study, ``conf/study/<name>.yaml``: variants x learning seeds at chosen sweep points,
    compared side by side (``snakemake --config study=<name>``)."""

    variants: Annotated[dict[Name, list[str]], Field(min_length=1)]
    """variant name -> its Hydra overrides, e.g. ``pca: [ablation=pca]``; ``[]`` is the experiment itself"""
    seeds: distinct_list(Annotated[int, Field(ge=0)]) = [0]
    """values of ``learn_seed``: each variant is learned once per seed, on the same data"""
    points: distinct_list(Annotated[list[Annotated[int, Field(ge=1)]], Field(min_length=2, max_length=2),
                                    AfterValidator(_two_categories_or_more)]) = [[7, 3]]
    """[object_k, bottleneck] sweep points at which every variant x seed is learned and evaluated"""
    reference: Name = "base"
    """the variant the others are compared with"""
    plan: bool = False
    """run closed-loop planning for every variant x seed too (about 90 s each at paper scale)"""


def group_defaults(group: str) -> dict:
    """The default values of a config group, interpolations unresolved (for Hydra's ConfigStore)."""
    return GROUPS[group]().model_dump(mode="python", warnings=False)


def root_defaults() -> dict:
    """The top-level keys' defaults (``exp_name`` is left for the experiment file: ``???``)."""
    return {"exp_name": "???", "seed": Root.model_fields["seed"].default,
            "learn_seed": Root.model_fields["learn_seed"].default, "paths": Paths().model_dump(), "dataset": None}


@functools.cache
def runtime_keys(model: type[BaseModel] = Root, prefix: str = "") -> tuple[str, ...]:
    """Dotted names of every ``runtime`` key: they do not change what a job writes."""
    keys: tuple[str, ...] = ()
    for name, field in model.model_fields.items():
        if isinstance(field.json_schema_extra, dict) and field.json_schema_extra.get("runtime"):
            keys += (prefix + name,)
        sub = section_type(field.annotation)
        if sub is not None:
            keys += runtime_keys(sub, prefix + name + ".")
    return keys


@functools.cache
def present_keys(model: type[BaseModel] = Root, prefix: str = "") -> frozenset[str]:
    """Dotted names of every key that every composition holds: each field of the sections, none
    of an optional one (``dataset``: null unless a contract is picked, whose file may leave a
    key out, which then takes Hydra's ``+``)."""
    keys: set[str] = set()
    for name, field in model.model_fields.items():
        sub = section_type(field.annotation)
        if sub is not None and sub is not field.annotation:  # an optional section
            continue
        keys.add(prefix + name)
        if sub is not None:
            keys |= present_keys(sub, prefix + name + ".")
    return frozenset(keys)


def section_type(annotation: Any) -> type[BaseModel] | None:
    """The section a field holds: its annotation, or the section of an ``Optional[...]`` one."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    members = [a for a in get_args(annotation) if a is not type(None)]
    if get_origin(annotation) is Union and len(members) == 1:
        return section_type(members[0])
    return None

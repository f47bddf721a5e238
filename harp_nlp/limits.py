"""The input limits of harp_nlp, in one place: every file, problem and command is checked
against them before anything is allocated, so that whatever passes finishes in bounded time
and memory (docs/reference/limits.md states the measured bounds).
"""
from __future__ import annotations

#: Problem files and measurement CSVs: larger files are refused unread (a 1000-link
#: ``joints_deg`` list is about 30 KiB).
MAX_FILE_BYTES = 1 << 20
#: YAML nodes, counted with every alias expanded (an alias bomb is refused before it is built).
MAX_YAML_NODES = 100_000
#: YAML nesting depth (a problem file needs 4).
MAX_YAML_DEPTH = 32
#: Links of one robot (the HARP has 20-50; the NLP of 1000 links solves in seconds).
MAX_LINKS = 1000
#: Tendons of one robot.
MAX_TENDONS = 64
#: ``Options.load_cap`` (and the C library's ``load.load_cap``): a joint that holds a million
#: times its own wrench counts as unbounded; beyond this the scaled loads leave double range.
MAX_LOAD_CAP = 1e6
#: Tendon-channel friction mu_t (``robot.tendon_friction``; docs/model.md §8.6): a tendon in a
#: polymer or metal channel has mu_t of about 0.05-0.3, and no dry pair exceeds about 1.
MAX_TENDON_FRICTION = 2.0
#: The capstan exponent mu_t W_{k,i} of any tendon at any joint, refused before exp is taken: a
#: tension ratio e^20 = 4.9e8 along one tendon (the pulled tendon's far end carries 2e-9 of its
#: base tension), far past any real snake (a +-3 deg vertical S at mu_t = 0.3: 1.8).
MAX_CAPSTAN_EXPONENT = 20.0
#: Joints of one closed-form batch call (problems x links), and so of a study chunk.
MAX_BATCH_JOINTS = 20_000_000
#: Load directions of one envelope.
MAX_DIRECTIONS = 200_000
#: Rows of one measurement CSV.
MAX_MEASUREMENTS = 10_000
#: Levels of one tension sweep (each is one solve).
MAX_LEVELS = 10_000
#: Monte Carlo samples of one payload distribution (and samples x links <= MAX_BATCH_JOINTS):
#: 10^6 samples of a 20-link snake take about a minute and 0.4 GB at most.
MAX_SAMPLES = 1_000_000
#: Sampled values of one Monte Carlo run (samples x uncertain inputs): about 55 bytes each at
#: the peak (draws, ranks, regression), so ~0.6 GB at the limit.
MAX_SAMPLE_VALUES = 10_000_000
#: Links of a snake that ``plan`` shapes (one IPOPT program over every joint: 20 s and 0.6 GB
#: at 60 links, growing as n^2.5), and of a ``--deployable`` plan (every depth held: n^2/2
#: joints; 7 s and 0.3 GB at 20 links, 70 s and 1.9 GB at 40).
#: A whole HARP's deployable plan also walks the gait (closed form, about 3 n^2 joint solves) on
#: each guess that is otherwise a plan: at most 3 gaits, 1.3-2.6 s each at 20 links.
MAX_PLAN_LINKS = 60
MAX_DEPLOYABLE_LINKS = 30
#: Uncertain inputs of one guaranteed payload (the box's dimensions; a 20-link snake's joint
#: angles are 40), and inputs x links: each optimisation step evaluates 2 x inputs + 1 problems,
#: so the work grows with both (minutes at the limit).
MAX_BOX_DIMENSIONS = 200
MAX_BOX_JOINTS = 20_000
#: Scenarios of one design study (grid product or random draws), checked before anything is
#: allocated; a study streams chunk by chunk, so memory does not grow with it.
MAX_STUDY_SCENARIOS = 100_000_000
#: Obstacles of one ``plan``, and obstacles x links^2: each adds a clearance constraint per link
#: sample, and its cost grows about as n^2 (CPU time measured: 20 obstacles on 20 links 8 s
#: against 2.7 s without; 6 on 60 links 40 s against 23 s without), so 20 obstacles on 20
#: links, 5 on 40, 2 on 60.
MAX_PLAN_OBSTACLES = 20
MAX_PLAN_OBSTACLE_LINKS_SQUARED = 8000
#: Links of a ``deploy --require-payload`` (one tension program per depth, each over the full
#: snake's joints: n^2 joint solves in all; 100 links take about 10 s, 1000 would take hours).
MAX_DEPLOY_TENSION_LINKS = 100
#: Links of a ``gait`` (6 n - 4 steps, each over its locked joints: about 3 n^2 joint solves, the
#: both-locked ones each a search over the share): by the closed form 20 links take about 1-4 s
#: and 100 links 30 s on one shared core; by the NLP (three IPOPT calls per both-locked step)
#: about 3-4 x the closed form's time.
MAX_GAIT_LINKS = 200
MAX_GAIT_NLP_LINKS = 50
#: Tendons of a tension program (``optimize``, ``deploy --require-payload``) in the ``worst``
#: tendon state: the program holds the box search's minimisers, and where a joint slips unloaded
#: every vertex the search visits (2K + 2), so its size grows with K (16 tendons, 20 links:
#: maximise 3 s, require 55 s; 64 ran past 150 s).
MAX_WORST_TENDONS = 16
#: ``optimize`` with both snakes locked (one IPOPT program: per joint, direction and sample load a
#: share and both contacts, 27 variables per joint and direction): links, and links x directions
#: (20 links on one core: 0.9 s and 76 MB in one direction, 12.3 s and 0.3 GB in 20).
MAX_BOTH_TENSION_LINKS = 50
MAX_BOTH_TENSION_JOINTS = 400
#: Joints (solves x links) one command solves with ``--method sweep`` (``tension-sweep``,
#: ``validate``; ``solve``, ``plot``, ``ros2`` per joint state and ``bench`` per file): the paper's
#: 0.05 N sweep costs 0.15-0.3 s per joint (10 solves of the 20-link vertical S took 32 s on one
#: shared core, 2026-12-20, and a minute on a busier day); beyond, refused up front.
MAX_SWEEP_JOINTS = 200
#: A study or an uncertainty run of a whole HARP (``robot.inner``) with both snakes locked: its
#: scenarios are grouped by robot, and each group's joints go through one closed-form search over
#: the share (docs/model.md §9.3), about 40 ms a group plus about 60 us a joint on one core. At
#: most MAX_BOTH_ROBOTS distinct robots (about 20 s) and MAX_BOTH_JOINTS joints in all (about 30 s).
#: The single-snake states go through the batch closed form, as an outer-only study does.
MAX_BOTH_ROBOTS = 500
MAX_BOTH_JOINTS = 400_000
#: The viewer's number boxes (``harp-nlp view``) accept these closed ranges; a value outside
#: gets a message naming the field and is not solved. Tendon tensions and the load, N:
VIEW_FORCE_N = (0.0, 1000.0)
#: Link-to-link friction mu_f (> 0; the paper calibrates 0.58), and tendon friction mu_t from 0:
VIEW_FRICTION = (0.01, 2.0)
#: Link length, channel length, the contact, ring and tendon radii, m (the paper's prototype:
#: 4.95 to 8.5 mm), and the load point's coordinates in the last link's frame, in either sign:
VIEW_LENGTH_M = (1e-4, 1.0)
#: Link mass, kg:
VIEW_LINK_MASS_KG = (0.0, 1.0)
#: A contact's friction mu_e along the body (0 allowed: a frictionless support, docs/model.md §3.2):
VIEW_CONTACT_FRICTION = (0.0, 2.0)
#: Known point loads of one problem (``loads:``), and so of the C library's array: each adds a
#: term to every joint it reaches (the closed-form batch with 3 loads costs ~1.1x without).
MAX_LOADS = 64
#: Contacts of one problem (``contacts:``): the whole-snake program has 3 unknowns per contact
#: and 18 parameters per contact and joint (20 links, 3 contacts: ~30 ms an IPOPT call).
MAX_CONTACTS = 16
#: links x contacts x directions of one ``optimize --contacts`` program (every joint a contact
#: reaches carries every contact's map in every direction; 50 x 16 x 5 takes ~22 s, 0.26 GB).
MAX_SUPPORTED_OPTIMIZE = 4000

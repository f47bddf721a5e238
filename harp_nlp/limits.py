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
#: Known point loads of one problem (``loads:``), and so of the C library's array: each adds a
#: term to every joint it reaches (the closed-form batch with 3 loads costs ~1.1x without).
MAX_LOADS = 64
#: Contacts of one problem (``contacts:``): the whole-snake program has 3 unknowns per contact
#: and 18 parameters per contact and joint (20 links, 3 contacts: ~30 ms an IPOPT call).
MAX_CONTACTS = 16
#: links x contacts x directions of one ``optimize --contacts`` program (every joint a contact
#: reaches carries every contact's map in every direction; 50 x 16 x 5 takes ~22 s, 0.26 GB).
MAX_SUPPORTED_OPTIMIZE = 4000

"""The paper's Tables 1-5, transcribed from its text (fractions, not percent).

The paper reports the SVM's object accuracy as 35.7% in Table 1 and 38% in Table 2;
both are kept as printed. Its test set has 4288 rows, 4 actions and K = 7 objects.
"""

from __future__ import annotations

TEST_ROWS = 4288
OBJECT_K = 7
BOTTLENECK = 3

# Table 1: argmax accuracy on the test split.
TABLE1 = {
    "svm": {"effect": 0.831, "object": 0.357, "action": 0.586},
    "bn": {"effect": 0.703, "object": 0.484, "action": 0.590},
}

# Table 2: hit rate of the set {x : p(x) > t}; the SVM row is its single prediction.
TABLE2_SVM = {"effect": 0.831, "object": 0.38, "action": 0.586}
TABLE2_BN = {
    0.33: {"effect": 0.708, "object": 0.491, "action": 0.597},
    0.25: {"effect": 0.814, "object": 0.692, "action": 0.842},
    0.15: {"effect": 0.923, "object": 0.813, "action": 0.930},
    0.0: {"effect": 1.0, "object": 1.0, "action": 1.0},
}

# Table 3: (action, object) tuples with p(a, o | e) > t. Exhaustive: 4288 x 4 x 7 = 120064.
TABLE3_EXHAUSTIVE = TEST_ROWS * 4 * OBJECT_K
TABLE3 = {
    0.33: {"tuples": 4156, "accuracy": 0.62},
    0.25: {"tuples": 7758, "accuracy": 0.85},
    0.18: {"tuples": 9460, "accuracy": 0.92},
}

# Table 4: effect from the action alone / the object alone, argmax.
TABLE4 = {
    "svm": {"action_only": 0.619, "object_only": 0.548},
    "bn": {"action_only": 0.581, "object_only": 0.536},
}

# Table 5: the network's threshold sets for the same two questions.
TABLE5_BN = {
    0.3: {"action_only": 0.541, "object_only": 0.256},
    0.25: {"action_only": 0.75, "object_only": 0.655},
}

"""The nodes of the factored affordance network, by name and role (light: the config
schema imports it at parse time to check lists and orders that name nodes).

The paper's network has one object, one action and one effect node. The factored network
splits the object into a shape category and a binned position, and the effect into named
discrete parts; ``aff.learn.factored`` computes every node's states from the features.

A role says what a node is to the effect, object and action questions and to the
``fixed`` graph (every object and action node a parent of every effect node, the paper's
O -> E <- A over the factored nodes). A table of other discrete columns (an external
dataset) brings its own names and roles; ``aff.learn.structure`` needs nothing else.
"""

from __future__ import annotations

ROLES = ("object", "action", "effect")

# name -> (role, what its states are)
FACTORED_NODES: dict[str, tuple[str, str]] = {
    "action": ("action", "the executed action, in the order of aff.data.shards.ACTIONS"),
    "shape": ("object", "shape category: K-means on the initial angle histograms (bn.nodes.shape_k)"),
    "position_x": ("object", "the initial centre's x, in equal-frequency bins (bn.nodes.position_bins)"),
    "position_y": ("object", "the initial centre's y, in equal-frequency bins (bn.nodes.position_bins)"),
    "visibility_change": ("effect", "0: still in view, 1: vanished"),
    "dx": ("effect", "the centre's x change, binned at bn.nodes.displacement_edges; last state: vanished"),
    "dy": ("effect", "the centre's y change, binned at bn.nodes.displacement_edges; last state: vanished"),
    "dz": ("effect", "the centre's z change, binned at bn.nodes.displacement_edges; last state: vanished"),
    "shape_change": ("effect", "K-means on the effect's angle histograms (bn.nodes.shape_change_k); "
                               "last state: vanished"),
}


def roles_of(nodes: dict[str, tuple[str, str]] = FACTORED_NODES) -> dict[str, str]:
    return {name: role for name, (role, _) in nodes.items()}


def nodes_with(role: str, roles: dict[str, str]) -> list[str]:
    return [name for name, r in roles.items() if r == role]


def default_order() -> list[list[str]]:
    """Causes before effects: the action and object nodes first (an effect cannot cause the
    object or the action), the effect nodes after them."""
    roles = roles_of()
    return [nodes_with("action", roles) + nodes_with("object", roles), nodes_with("effect", roles)]

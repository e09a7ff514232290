"""The simulated robot world: PyBullet table, Franka Panda, objects, actions, range camera.

Import the submodules you need (``aff.sim.world``, ``aff.sim.dataset``...); this package
itself imports nothing, so that importing one light submodule does not load pybullet.
"""

"""The simulated robot world: PyBullet table, Franka Panda, objects, actions, range camera.

Import the submodules you need (``aff.sim.world``, ``aff.sim.dataset``...); this package
itself imports nothing heavy so that ``aff.sim.config`` can be read at Snakemake parse time.
"""

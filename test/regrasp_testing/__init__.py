"""The tests' shared helpers, one package (on the path by pyproject's `[tool.pytest.ini_options]
pythonpath`): the fault rig (`faults`), the recorder's graph and synthetic bags (`bags_graph`,
`bags_synthetic`), the property-based tests' strategies (`properties`), URDF fixtures (`urdfs`),
the emulated Dynamixel core (`hardware`) and the pool of demo processes (`demo_pool`)."""

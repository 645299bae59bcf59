"""The vehicle: parameters, Exudyn model, track input and ride evaluation.

Exudyn is imported only by the modules that build and solve multibody systems
(:mod:`vehicle.exudyn_connector`, :mod:`vehicle.element_rig`); import them
explicitly.
"""

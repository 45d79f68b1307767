"""The deliberation layer as a library: an HTN planner with SHOP2 semantics (``planner.shop``), safe
OWL reading (``planner.owl``), and the pipeline from OWL knowledge to a robot-specific CRAM plan
(``planner.deliberation``). Pure Python: never imports Django or the simulator."""

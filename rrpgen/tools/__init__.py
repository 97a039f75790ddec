"""The user tools on top of the pipeline: ``show`` (the equations, in text, Markdown or LaTeX),
``plot`` (a picture of the robot at a configuration), ``check`` (the derivations against each
other), ``new`` (a starter spec)."""

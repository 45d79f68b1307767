"""Live pages: what the site pushes to browsers over websockets (Django Channels) while jobs run -- the
dashboard's rows, a job's status, a simulation's scene and frames for the live 3D viewer."""

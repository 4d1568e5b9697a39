"""Domain core: everything that happens inside a trial (specs, worlds, interfaces, shared control).

Pure Python: never imports the server, web frameworks or databases.
"""

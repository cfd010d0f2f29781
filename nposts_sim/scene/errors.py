"""Scene validation errors: one message naming the file, the key path and the problem."""
from nposts_sim.errors import InputError


class SceneError(InputError):
    def __init__(self, path, problem, source=None):
        self.key_path = path
        self.problem = problem
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{path or '<scene>'}: {problem}")

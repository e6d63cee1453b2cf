"""One row at a time through the generated C's batch entry points, with the C buffers allocated once.

A closed loop (`verify.physics.closed_loop`) calls each piece of the controller once per period on one
row of Python numbers. `codegen.binding.Library`'s batch calls build NumPy arrays and ctypes pointers for
every call, which costs more than the C itself; a `RowCall` fills a ctypes array it owns, calls the same
C function and returns Python floats, the same doubles bit for bit. An instance is not shared between
threads (its buffers are the call's state): make one per run.
"""
import ctypes


class RowCall:
    """``fn(1, row, out, code)`` of a batch entry point ``void f(int n, const double *in, double *out, int *codes)``.

    Parameters
    ----------
    fn : ctypes function
        An entry point of `codegen.binding.Library.lib` with that signature.
    width_in, width_out : int
        Numbers per input and output row (`codegen.binding`'s row layouts).

    Examples
    --------
    >>> from codegen.binding import WHEEL_WIDTH, load
    >>> wheels = RowCall(load().lib.asmc_sil_wheels_batch, WHEEL_WIDTH, 3)
    >>> wheels((1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 10.0))   # 1 m/s straight on 0.5 m wheels
    ([2.0, 2.0, 1.0], 0)
    """

    def __init__(self, fn, width_in, width_out):
        self.fn = fn
        self.row, self.out, self.code = (ctypes.c_double * width_in)(), (ctypes.c_double * width_out)(), \
            (ctypes.c_int * 1)()

    def __call__(self, row):
        """(out as a list of floats, return code) of one row (a sequence of ``width_in`` numbers)."""
        self.row[:] = row  # ValueError on another length
        self.fn(1, self.row, self.out, self.code)
        return self.out[:], self.code[0]


class EstimatorStep:
    """One period of an estimator entry point ``int f(const double *params, const double *vehicle, int n,
    const double *in, double *out)`` whose row is (state, inputs) and whose out is (results, new state):
    params and vehicle held, the state carried from out to the next row inside the C buffers (copied as
    bytes, never through Python numbers).

    Parameters
    ----------
    fn : ctypes function
    params, vehicle : sequences of numbers
    state : sequence of numbers
        The state to start from (``asmc_est_sil_init``'s or ``asmc_slope_sil_init``'s).
    n_inputs, n_results : int
        Numbers per period after the state in a row, and before the new state in out.

    Examples
    --------
    >>> from codegen.binding import load
    >>> from derivations.estimator_numeric import DEFAULT_ESTIMATOR
    >>> lib = load()
    >>> _, state = lib.estimator_init(DEFAULT_ESTIMATOR.as_tuple(), (0.3, 1.0))
    >>> step = EstimatorStep(lib.lib.asmc_est_sil_rows, DEFAULT_ESTIMATOR.as_tuple(), (0.3, 1.0), state, 6, 4)
    >>> step((0.0, 0.0, 0.0, 0.0, 0.0, 0.01))   # init code; (code, sigma, i_left, i_right) of the first update
    (0, [0.0, 0.0, 0.0, 0.0])
    """

    def __init__(self, fn, params, vehicle, state, n_inputs, n_results):
        self.fn, self.n_state, self.n_results = fn, len(state), n_results
        self.params, self.vehicle = (ctypes.c_double * len(params))(*params), (ctypes.c_double * len(vehicle))(*vehicle)
        self.row = (ctypes.c_double * (self.n_state + n_inputs))(*state, *([0.0] * n_inputs))
        self.out = (ctypes.c_double * (n_results + self.n_state))()
        size = ctypes.sizeof(ctypes.c_double)
        self._carry = ctypes.addressof(self.row), ctypes.addressof(self.out) + n_results * size, self.n_state * size

    @property
    def state(self):
        """The state the next period starts from, as a tuple of floats."""
        return tuple(self.row[:self.n_state])

    def __call__(self, inputs):
        """(the init code, the results as a list of floats) of one period; the new state is kept."""
        self.row[self.n_state:] = inputs
        code = self.fn(self.params, self.vehicle, 1, self.row, self.out)
        ctypes.memmove(*self._carry)
        return code, self.out[:self.n_results]

# Copyright 2026 truckseat_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Optional compilation: ``njit`` from numba when it is installed, a no-op otherwise.

The kernels are written in the subset of Python that numba compiles, so the package keeps
working (slowly) without numba. Set ``TRUCKSEAT_NO_JIT=1`` to force the pure-Python path.
"""

import os

JIT_ENABLED = False
if os.environ.get('TRUCKSEAT_NO_JIT', '') not in ('1', 'true', 'yes'):
    try:
        import numba

        JIT_ENABLED = True
    except ImportError:  # pragma: no cover - exercised only without numba
        numba = None


#: Whether numba can compile a function without its reference counting (``_nrt=False``).
NO_NRT = JIT_ENABLED and hasattr(numba.core.options.DefaultOptions, '_nrt')


def njit(*args, nrt=True, **kwargs):
    """
    Compile with numba (``cache=True, nogil=True``) when it is available.

    ``nrt=False`` compiles without numba's reference counting (its ``_nrt`` option, where
    this numba has it): for kernels that allocate nothing and only borrow the arrays they are
    given. Every array view or tuple member such a kernel takes inside its loops otherwise
    costs an atomic increment/decrement pair that numba cannot always prune (measured: 25 % of
    the adaptive batch's time, 28 % of the fixed tick's).
    """
    if JIT_ENABLED:
        kwargs.setdefault('cache', True)
        kwargs.setdefault('nogil', True)
        if not nrt and NO_NRT:
            kwargs['_nrt'] = False
        return numba.njit(*args, **kwargs)
    if args and callable(args[0]):
        return args[0]
    return lambda f: f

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
``truckseat-study control``: active seat laws against the passive seat on ISO 8608 roads.

Not implemented yet (issue 12).
"""

from __future__ import annotations

from . import common
from .common import EXIT_USAGE

HELP = 'not implemented yet (issue 12): active seat study'


def add_arguments(parser) -> None:
    """Add the subcommand's options to ``parser``."""
    parser.add_argument('-o', '--output', required=True, metavar='OUT')


def run(args) -> int:
    """Run the subcommand; return the exit code."""
    common.err('truckseat-study', 'control: not implemented yet')
    return EXIT_USAGE

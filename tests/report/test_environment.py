"""A report run's environment keeps pyarrow's allocator single-threaded without dropping the
user's own allocator options."""
from __future__ import annotations

from intent.report.environment import SINGLE_THREADED_IMPORTS, single_threaded_imports


def test_the_allocator_option_is_added_after_the_users_own():
    assert single_threaded_imports({}) == SINGLE_THREADED_IMPORTS
    assert single_threaded_imports({"JE_ARROW_MALLOC_CONF": ""}) == SINGLE_THREADED_IMPORTS
    # jemalloc reads left to right, the last setting wins: the user's narenas stays, and a
    # background thread the user asked for is overridden by the run's
    assert single_threaded_imports({"JE_ARROW_MALLOC_CONF": "narenas:2,"}) == {
        "JE_ARROW_MALLOC_CONF": "narenas:2,background_thread:false"}
    assert single_threaded_imports({"JE_ARROW_MALLOC_CONF": "background_thread:true"}) == {
        "JE_ARROW_MALLOC_CONF": "background_thread:true,background_thread:false"}
    assert single_threaded_imports(
        {"JE_ARROW_MALLOC_CONF": "background_thread:false"}) == SINGLE_THREADED_IMPORTS

import os

from drapecap.core.threads import BLAS_THREAD_VARIABLES, single_threaded_blas


class TestSingleThreadedBlas:
    def test_sets_one_thread_where_unset(self, monkeypatch):
        for name in BLAS_THREAD_VARIABLES:
            monkeypatch.delenv(name, raising=False)
        single_threaded_blas()
        assert [os.environ[n] for n in BLAS_THREAD_VARIABLES] == ["1"] * len(BLAS_THREAD_VARIABLES)

    def test_user_setting_wins(self, monkeypatch):
        monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")
        single_threaded_blas()
        assert os.environ["OPENBLAS_NUM_THREADS"] == "2"

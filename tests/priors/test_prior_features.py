"""Initial word features: GloVe package, GloVe text files, multi-word names."""
from __future__ import annotations

import numpy as np
import pytest

from revolt.priors.features import glove_package_vectors, glove_text_vectors, split_words, word_vectors


def test_split_words():
    assert split_words("chest_of_drawers") == ["chest", "of", "drawers"]
    assert split_words("living room") == ["living", "room"]


def test_multi_word_name_is_the_mean_of_its_words():
    v = glove_package_vectors(["tv_monitor", "tv", "monitor"])
    assert v.shape == (3, 50)
    assert np.allclose(v[0], (v[1] + v[2]) / 2, atol=1e-6)
    unit = word_vectors(["tv_monitor", "gym_equipment"])
    assert np.allclose(np.linalg.norm(unit, axis=1), 1.0, atol=1e-5)


def test_glove_text_file(tmp_path):
    p = tmp_path / "glove.txt"
    p.write_text("chest 1 0 0\nof 0 1 0\ndrawers 0 0 1\nbed 2 2 2\n")
    v = glove_text_vectors(["chest_of_drawers", "bed"], p)
    assert np.allclose(v, [[1 / 3, 1 / 3, 1 / 3], [2, 2, 2]])
    assert word_vectors(["bed"], str(p)).shape == (1, 3)
    (tmp_path / "bad.txt").write_text("bed 1 2\nchest 1 2 3\n")
    with pytest.raises(ValueError, match=r"bad.txt:2: vector of 'chest' has 3 values, expected 2"):
        glove_text_vectors(["chest", "bed"], tmp_path / "bad.txt")


def test_unknown_names_and_sources_are_errors(tmp_path):
    with pytest.raises(ValueError, match="no word vector for 'qwxzv_plugh'"):
        word_vectors(["chair", "qwxzv_plugh"])
    with pytest.raises(ValueError, match="data.features must be"):
        word_vectors(["chair"], "word2vec")
    with pytest.raises(FileNotFoundError, match="GloVe file"):
        word_vectors(["chair"], str(tmp_path / "missing" / "glove.txt"))

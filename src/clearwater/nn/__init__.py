"""The learned method's network: its numpy forward pass, its compiled fast forms and its weights files.

Enhancing needs only numpy and numba; the training code (:mod:`clearwater.train`, with
PyTorch) builds the same network.
"""

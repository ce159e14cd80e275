% Which classes hold a quality in more than a threshold of their instances?
%
% Input:  KB facts quality/2, membership/3
% Const:  q, a quality label (default support_3); threshold, per mille (default 500)
% Output: above(C,M): M per mille of class C's instances hold q, and M > threshold
%
% An unknown quality makes the program unsatisfiable, so a typo is an error rather than
% an empty answer.
#const q = support_3.
#const threshold = 500.

above(C,M) :- membership(C,q,M), M > threshold.
:- not quality(q,_).

#show above/2.

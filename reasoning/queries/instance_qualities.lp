% What are the qualities of an observed instance?
%
% Input:  KB facts instance/1, quality/2, quality_index/2, holds/2
% Const:  target, an instance name (default cup_1; quote names that are not clingo
%         constants: --const 'target="Red Cup"')
% Output: quality_of(P,Q,N): the instance holds quality Q, the N-th of property P
%
% An unknown instance makes the program unsatisfiable, so a typo is an error rather
% than an empty answer.
#const target = cup_1.

quality_of(P,Q,N) :- holds(target,Q), quality(Q,P), quality_index(Q,N).
:- not instance(target).

#show quality_of/3.
